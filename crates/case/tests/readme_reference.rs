//! The case-file reference lists exactly the keys the case parser accepts.
//!
//! `docs/case-file.md` at the workspace root has a Markdown table under the heading
//! `## Case file reference` whose rows start with a key in backticks as a dotted path
//! (`geometry.size`, `schedule.rate` for the `[[schedule]]` entries,
//! `boundary.xmin.flow`). This test collects those keys and compares them, as sets, with
//! [`blockfrac_case::schema_keys`], the dotted keys from the parser's own lists: a key
//! added to or removed from the parser without the reference, or the other way round, fails
//! here, naming the keys missing on either side.

use std::collections::BTreeSet;

/// The case-file reference, read at test time from the workspace root.
const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/case-file.md");

/// The heading of the reference table.
const HEADING: &str = "## Case file reference";

/// The keys of the table under [`HEADING`]: the first cell of every row that starts with a
/// backticked key, in order. The section ends at the next heading of level 1 or 2. A
/// first cell that starts with a backtick but is not one backticked key is an error.
fn reference_keys(readme: &str) -> Result<Vec<String>, String> {
    let mut lines = readme
        .lines()
        .skip_while(|l| l.trim_end() != HEADING)
        .peekable();
    if lines.next().is_none() {
        return Err(format!("docs/case-file.md has no heading `{HEADING}`"));
    }
    let mut keys = Vec::new();
    for line in lines.take_while(|l| !(l.starts_with("# ") || l.starts_with("## "))) {
        let Some(row) = line.trim().strip_prefix('|') else {
            continue;
        };
        let first = row.split('|').next().unwrap_or_default().trim();
        if !first.starts_with('`') {
            continue; // the header row, the separator row
        }
        let key = first
            .strip_prefix('`')
            .and_then(|k| k.strip_suffix('`'))
            .filter(|k| !k.is_empty() && !k.contains('`') && !k.contains(char::is_whitespace))
            .ok_or_else(|| {
                format!("the first cell `{first}` of a row is not one key in backticks")
            })?;
        keys.push(key.to_string());
    }
    Ok(keys)
}

/// The keys that occur more than once, sorted.
fn duplicates(keys: &[String]) -> Vec<&str> {
    let mut seen = BTreeSet::new();
    let mut twice = BTreeSet::new();
    for k in keys {
        if !seen.insert(k.as_str()) {
            twice.insert(k.as_str());
        }
    }
    twice.into_iter().collect()
}

#[test]
fn the_reference_lists_every_key_of_the_case_file_and_no_other() {
    let text = std::fs::read_to_string(REFERENCE)
        .unwrap_or_else(|e| panic!("cannot read {REFERENCE}: {e}"));
    let keys = reference_keys(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !keys.is_empty(),
        "docs/case-file.md has no key rows under `{HEADING}`"
    );
    let twice = duplicates(&keys);
    assert!(
        twice.is_empty(),
        "docs/case-file.md's `{HEADING}` lists these keys more than once: {twice:?}"
    );

    let readme: BTreeSet<&str> = keys.iter().map(String::as_str).collect();
    let schema: BTreeSet<&str> = blockfrac_case::schema_keys().into_iter().collect();
    let not_in_readme: Vec<&str> = schema.difference(&readme).copied().collect();
    let not_in_parser: Vec<&str> = readme.difference(&schema).copied().collect();
    assert!(
        not_in_readme.is_empty() && not_in_parser.is_empty(),
        "docs/case-file.md's `{HEADING}` and the case parser disagree\n  \
         accepted by the parser, missing from the reference: {not_in_readme:?}\n  \
         listed in the reference, not accepted by the parser: {not_in_parser:?}"
    );
}

#[test]
fn the_table_reader_takes_the_first_backticked_cell_of_each_row() {
    let text = "# t\n\n## Other\n| `not.this` | x |\n\n## Case file reference\n\nProse `a.b`.\n\n\
                | key | unit |\n| --- | --- |\n| `geometry.size` | m |\n|`schedule.rate`| m3/s |\n\
                ### A subsection\n| `boundary.xmin.flow` | word |\n\n## Next\n| `after.end` | x |\n";
    assert_eq!(
        reference_keys(text).unwrap(),
        ["geometry.size", "schedule.rate", "boundary.xmin.flow"]
    );
    assert!(reference_keys("# t\n| `a.b` | x |\n").is_err());
    assert!(reference_keys("## Case file reference\n| `a` or `b` | x |\n").is_err());
    let keys: Vec<String> = ["a", "b", "a"].map(String::from).to_vec();
    assert_eq!(duplicates(&keys), ["a"]);
}
