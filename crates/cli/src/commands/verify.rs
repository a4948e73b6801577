//! `blockfrac verify [--full]`: the verification table.

use std::time::Instant;

use blockfrac_sim::verification::{run_all, Size};

use super::{CliError, Output};

/// Run every verification case, print the table, fail (exit 1) if any row fails.
pub fn run(full: bool, out: &Output) -> Result<(), CliError> {
    let size = if full { Size::Full } else { Size::Smoke };
    let t0 = Instant::now();
    out.say(format!(
        "verification, {} size (each row: computed against an independent analytical reference)",
        if full { "full" } else { "smoke" }
    ));
    let rows = run_all(size).map_err(|e| CliError::Failed(e.to_string()))?;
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
