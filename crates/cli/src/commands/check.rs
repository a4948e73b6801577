//! `blockfrac check CASE`: validate without running.

use std::path::Path;

use blockfrac_mesh::generate::MAX_TETRAHEDRA;

use super::{build_model, growth_line, load_case, mesh_estimate, CliError, Console};

/// Validate the case file and make every check `mesh` and `run` make on it before their
/// work, so that a case that passes does not fail on its inputs later: the case file's
/// types, units, ranges and files; what `run` refuses ([`super::run::inputs`]); the mesh
/// ([`mesh_estimate`]): for the built-in generator its parameter checks and its
/// estimated block count within its limit, without meshing; a Gmsh file is read and its
/// block model built (the only check that reads a mesh). A failure is an input error
/// (exit 2) naming the key. When valid, print a summary: the schedule, how fractures grow
/// (`[joints] growth`, resolved) and the block count (estimated, or counted in the Gmsh
/// file).
pub fn run(path: &Path, out: &Console) -> Result<(), CliError> {
    let case = load_case(Some(path))?;
    super::run::inputs(&case)?;
    let blocks = match mesh_estimate(&case)? {
        Some(n) => format!(
            "mesh: built-in generator, about {} blocks (its estimate; limit {MAX_TETRAHEDRA:.0e})",
            grouped(significant(n))
        ),
        None => {
            let m = build_model(&case)?;
            format!(
                "mesh: {}, {} blocks",
                m.source,
                grouped(m.blocks.blocks.len() as u64)
            )
        }
    };
    out.say(format!(
        "{}: valid ({} schedule stages, {:.0} s of injection schedule)",
        path.display(),
        case.schedule.len(),
        case.schedule.iter().map(|s| s.duration).sum::<f64>()
    ));
    out.say(growth_line(&case));
    out.say(blocks);
    Ok(())
}

/// `n` (>= 0) rounded to three significant figures.
fn significant(n: f64) -> u64 {
    let n = n.max(0.0).round() as u64;
    let mut unit = 1;
    while n / unit >= 1000 {
        unit *= 10;
    }
    n.saturating_add(unit / 2) / unit * unit
}

/// `n` with its digits grouped by thousands: `93,800`.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut s = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, d) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            s.push(',');
        }
        s.push(d);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_rounded_to_three_figures_and_grouped() {
        assert_eq!(grouped(significant(93_750.0)), "93,800");
        assert_eq!(grouped(significant(7.5e8)), "750,000,000");
        assert_eq!(grouped(significant(999.6)), "1,000");
        assert_eq!(grouped(significant(42.0)), "42");
        assert_eq!(grouped(4174), "4,174");
        assert_eq!(grouped(0), "0");
    }
}
