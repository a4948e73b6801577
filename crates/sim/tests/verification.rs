//! The verification cases at smoke size: every row within its tolerance.

use blockfrac_sim::verification::{run_all, Size};

#[test]
fn smoke_verification_rows_all_pass() {
    let rows = run_all(Size::Smoke).expect("the cases run");
    assert!(rows.len() >= 30, "{} rows", rows.len());
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| !r.pass())
        .map(|r| r.to_string())
        .collect();
    assert!(failed.is_empty(), "failed rows:\n{}", failed.join("\n"));
}
