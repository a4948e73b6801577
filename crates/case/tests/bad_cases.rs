//! Every fixture in `tests/fixtures/bad/` is a small variation of the reference case with
//! one fault. Its first line is `# expect: <key path>`: loading it must fail, without
//! panicking, with a message naming that key.

use std::path::{Path, PathBuf};

fn fixtures() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bad");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("fixture folder")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

fn expected_key(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("fixture text");
    let first = text.lines().next().unwrap_or_default();
    first
        .strip_prefix("# expect: ")
        .unwrap_or_else(|| {
            panic!(
                "{}: first line must be '# expect: <key path>'",
                path.display()
            )
        })
        .trim()
        .to_string()
}

#[test]
fn every_bad_fixture_fails_naming_its_key() {
    let files = fixtures();
    assert!(files.len() >= 24, "only {} fixtures", files.len());
    let mut failures = Vec::new();
    for f in &files {
        let key = expected_key(f);
        let result = std::panic::catch_unwind(|| blockfrac_case::load(f));
        match result {
            Err(_) => failures.push(format!("{}: panicked", f.display())),
            Ok(Ok(_)) => failures.push(format!("{}: was accepted", f.display())),
            Ok(Err(e)) => {
                let msg = e.to_string();
                let origin = f.display().to_string();
                let named = msg
                    .lines()
                    .any(|l| l.starts_with(&origin) && l.contains(&format!(" {key}: ")));
                if !named {
                    failures.push(format!(
                        "{}: expected key '{key}', got:\n{msg}",
                        f.display()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn bad_fixtures_fail_with_a_single_problem() {
    // One fault per fixture: the validator should not cascade into unrelated complaints.
    for f in fixtures() {
        if let Err(e) = blockfrac_case::load(&f) {
            assert_eq!(e.problems().len(), 1, "{}:\n{e}", f.display());
        }
    }
}

#[test]
fn the_reference_case_loads_from_its_file() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper_xlot.toml");
    let c = blockfrac_case::load(&p).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c, blockfrac_case::reference());
}

/// `cargo test -p blockfrac-case --test bad_cases -- --ignored --nocapture` prints every
/// fixture's message, for review.
#[test]
#[ignore]
fn print_messages() {
    for f in fixtures() {
        if let Err(e) = blockfrac_case::load(&f) {
            println!("{e}");
        }
    }
}
