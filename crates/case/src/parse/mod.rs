//! Reading and validating a case file: a walk over the spanned TOML tree that collects
//! every problem it can, each with its key path and position.
//!
//! Each table is read by a [`reader::TableReader`] that accepts only the keys
//! [`keys`] lists for it; the table readers live beside the tables they read
//! ([`geometry`], [`materials`], [`stress`], [`injection`], [`settings`]).

mod geometry;
mod injection;
pub(crate) mod keys;
mod materials;
mod problems;
mod reader;
mod settings;
mod stress;
mod values;

use std::path::Path;

use toml::de::DeTable;

use crate::error::{CaseError, Problem};
use crate::schema::{Boundary, Case, OutputSettings, Solver};
use problems::{line_col, Problems};
use reader::TableReader;

/// Nesting deeper than this is refused before parsing (guards the recursive parser).
const MAX_NESTING: usize = 64;

/// Guard against pathological nesting before the recursive TOML parser sees it: the
/// byte offset of the first bracket or brace nested deeper than [`MAX_NESTING`].
fn nesting_too_deep(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut in_str: Option<char> = None;
    let mut escaped = false;
    let mut comment = false;
    for (i, c) in text.char_indices() {
        if comment {
            comment = c != '\n';
            continue;
        }
        if let Some(q) = in_str {
            if escaped {
                escaped = false;
            } else if c == '\\' && q == '"' {
                escaped = true;
            } else if c == q || c == '\n' {
                in_str = None;
            }
            continue;
        }
        match c {
            '#' => comment = true,
            '"' | '\'' => in_str = Some(c),
            '[' | '{' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(i);
                }
            }
            ']' | '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

/// Parse and validate a case from its text.
///
/// `origin` names the text in messages (usually the file name); `base_dir` is the folder
/// relative paths (the mesh file) are resolved against.
pub fn parse_str(text: &str, origin: &str, base_dir: &Path) -> Result<Case, CaseError> {
    let mut problems = Problems::new(text);
    let case = if let Some(at) = nesting_too_deep(text) {
        problems.push(
            Some(at..at),
            "syntax",
            format!("arrays or tables nested deeper than {MAX_NESTING} levels"),
        );
        None
    } else {
        let (root, errors) = DeTable::parse_recoverable(text);
        if errors.is_empty() {
            let top = TableReader::new(String::new(), root.get_ref(), None, &keys::CASE);
            build(&mut problems, top, base_dir)
        } else {
            for e in errors {
                let reason = e.message().trim().replace('\n', " ");
                problems.push(e.span(), "syntax", reason);
            }
            None
        }
    };
    if problems.is_empty() {
        if let Some(c) = case {
            return Ok(c);
        }
        // Defensive: a missing value must have been reported.
        problems.push(
            None,
            "case",
            "could not be read (internal: no problem recorded)",
        );
    }
    Err(CaseError::Invalid {
        origin: origin.to_string(),
        problems: problems.into_sorted(),
    })
}

/// Read, parse and validate a case file; the mesh file is resolved against its folder.
pub fn load(path: &Path) -> Result<Case, CaseError> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CaseError::Read {
        origin: origin.clone(),
        source,
    })?;
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let off = e.utf8_error().valid_up_to();
            let valid = String::from_utf8_lossy(&e.as_bytes()[..off]).into_owned();
            let (line, column) = line_col(&valid, off);
            return Err(CaseError::Invalid {
                origin,
                problems: vec![Problem {
                    line: Some(line),
                    column: Some(column),
                    key: "syntax".into(),
                    reason: "the file is not valid UTF-8 text".into(),
                }],
            });
        }
    };
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    parse_str(&text, &origin, base)
}

/// Read the whole of table `t` with `read`, then report its unknown keys.
fn read_table<'a, 'i, T>(
    problems: &mut Problems,
    mut t: TableReader<'a, 'i>,
    read: impl FnOnce(&mut Problems, &mut TableReader<'a, 'i>) -> Option<T>,
) -> Option<T> {
    let value = read(problems, &mut t);
    t.reject_unknown_keys(problems);
    value
}

/// Read every table of the top level `top`, in order (later tables take defaults from
/// earlier ones), and report the unknown keys.
fn build(problems: &mut Problems, mut top: TableReader, base_dir: &Path) -> Option<Case> {
    let title = top
        .optional_str(problems, "title")
        .unwrap_or_default()
        .to_string();
    let geometry = top
        .sub_table(problems, "geometry", true)
        .and_then(|t| read_table(problems, t, geometry::geometry));
    let mesh = top.sub_table(problems, "mesh", true).and_then(|t| {
        read_table(problems, t, |p, t| {
            geometry::mesh(p, t, base_dir, geometry.as_ref())
        })
    });
    let rock = top
        .sub_table(problems, "rock", true)
        .and_then(|t| read_table(problems, t, materials::rock));
    let blocks = match top.sub_table(problems, "blocks", false) {
        Some(t) => read_table(problems, t, materials::blocks).map(Some),
        None => Some(None),
    };
    let joints = top
        .sub_table(problems, "joints", true)
        .and_then(|t| read_table(problems, t, |p, t| materials::joints(p, t, rock.as_ref())));
    let stress = top
        .sub_table(problems, "stress", true)
        .and_then(|t| read_table(problems, t, stress::stress));
    let fluid = top
        .sub_table(problems, "fluid", true)
        .and_then(|t| read_table(problems, t, injection::fluid));
    let wellbore = top.sub_table(problems, "wellbore", true).and_then(|t| {
        read_table(problems, t, |p, t| {
            injection::wellbore(p, t, stress.as_ref())
        })
    });
    let schedule = injection::schedule(problems, &mut top);
    let boundary = match top.sub_table(problems, "boundary", false) {
        Some(t) => read_table(problems, t, settings::boundary),
        None => Some(Boundary::default()),
    };
    let solver = match top.sub_table(problems, "solver", false) {
        Some(t) => read_table(problems, t, settings::solver),
        None => Some(Solver::default()),
    };
    let total = schedule
        .as_ref()
        .map(|s| s.iter().map(|st| st.duration).sum::<f64>());
    let output = match top.sub_table(problems, "output", false) {
        Some(t) => read_table(problems, t, |p, t| settings::output(p, t, total)),
        None => Some(OutputSettings::default()),
    };
    top.reject_unknown_keys(problems);
    Some(Case {
        title,
        geometry: geometry?,
        mesh: mesh?,
        rock: rock?,
        blocks: blocks?,
        joints: joints?,
        stress: stress?,
        fluid: fluid?,
        wellbore: wellbore?,
        schedule: schedule?,
        boundary: boundary?,
        solver: solver?,
        output: output?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nesting_guard() {
        let deep = format!("a = {}{}", "[".repeat(100), "]".repeat(100));
        assert!(nesting_too_deep(&deep).is_some());
        assert!(nesting_too_deep("a = \"[[[[[[[[[\" # [[[[[[[").is_none());
    }
}
