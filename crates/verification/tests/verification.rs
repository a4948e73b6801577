//! The verification cases at smoke size.

use blockfrac_verification::{crack, run_all, Size};

/// Every smoke row within its tolerance (Sneddon has no smoke size; its convergence is
/// checked below and its rows run in `blockfrac verify --full`).
#[test]
fn smoke_verification_rows_pass() {
    let rows = run_all(Size::Smoke).expect("the cases run").rows;
    assert!(rows.len() >= 39, "{} rows", rows.len());
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| !r.pass())
        .map(|r| r.to_string())
        .collect();
    assert!(failed.is_empty(), "failed rows:\n{}", failed.join("\n"));
}

/// Sneddon: refining the penny's front from 30 to 10 mm (disc edge 30 mm) reduces both
/// errors (centre opening and crack volume) by a quarter at least, and the computed crack
/// is too stiff, as a conforming constant-strain discretisation must be.
#[test]
fn sneddon_error_falls_with_refinement() {
    let coarse = crack::rows_with_tip(Size::Smoke, 0.03, 0.03).unwrap();
    let fine = crack::rows_with_tip(Size::Smoke, 0.03, 0.01).unwrap();
    for (c, f) in coarse.iter().zip(&fine) {
        assert!(f.error < 0.75 * c.error, "{c}\n{f}");
        assert!(c.computed < c.reference && f.computed < f.reference);
    }
}
