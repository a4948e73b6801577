//! `blockfrac check CASE`: validate without running.

use std::path::Path;

use super::{growth_line, load_case, CliError, Console};

/// Validate the case file; print a summary when it is valid: the schedule, and how
/// fractures grow (`[joints] growth`, resolved).
pub fn run(path: &Path, out: &Console) -> Result<(), CliError> {
    let case = load_case(Some(path))?;
    out.say(format!(
        "{}: valid ({} schedule stages, {:.0} s of injection schedule)",
        path.display(),
        case.schedule.len(),
        case.schedule.iter().map(|s| s.duration).sum::<f64>()
    ));
    out.say(growth_line(&case));
    Ok(())
}
