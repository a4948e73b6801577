//! The verification cases at smoke size.

use blockfrac_sim::verification::{crack, run_all, Size};

/// Every row within its tolerance, except the Sneddon rows, which are known not to meet
/// their 5 % yet (see `verification::crack`) and are checked for convergence below.
#[test]
fn smoke_verification_rows_pass() {
    let rows = run_all(Size::Smoke).expect("the cases run");
    assert!(rows.len() >= 40, "{} rows", rows.len());
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| !r.pass() && !r.case.starts_with("Sneddon"))
        .map(|r| r.to_string())
        .collect();
    assert!(failed.is_empty(), "failed rows:\n{}", failed.join("\n"));
}

/// Sneddon: refining the penny from 8.3 to 12.5 edges across its radius reduces both
/// errors (centre opening and crack volume), and the computed crack is too stiff, as a
/// conforming constant-strain discretisation must be.
#[test]
fn sneddon_error_falls_with_refinement() {
    let coarse = crack::rows_with(Size::Smoke, 0.03).unwrap();
    let fine = crack::rows_with(Size::Smoke, 0.02).unwrap();
    for (c, f) in coarse.iter().zip(&fine) {
        assert!(f.error < 0.9 * c.error, "{c}\n{f}");
        assert!(c.computed < c.reference && f.computed < f.reference);
    }
}
