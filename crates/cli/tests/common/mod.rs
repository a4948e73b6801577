//! What the CLI's end-to-end tests share: running the binary, the repository root, case
//! documents written to files, the small case, a run folder's time series.
#![allow(dead_code)] // each test file uses its own share of these

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the `blockfrac` binary with `args`.
pub fn blockfrac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_blockfrac"))
        .args(args)
        .output()
        .expect("the blockfrac binary runs")
}

/// The repository's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A command's output as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Set `[table] key = value` in a case document.
pub fn set_key(doc: &mut toml::Table, table: &str, key: &str, value: impl Into<toml::Value>) {
    doc[table]
        .as_table_mut()
        .unwrap()
        .insert(key.into(), value.into());
}

/// Write the case document `doc` to `dir/name`.
pub fn write_case(dir: &Path, name: &str, doc: &toml::Table) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, toml::to_string(doc).unwrap()).unwrap();
    path
}

/// The reference case as a table.
pub fn reference_doc() -> toml::Table {
    let reference = std::fs::read_to_string(root().join("examples/paper_xlot.toml")).unwrap();
    reference.parse().unwrap()
}

/// The reference case with a small model: a 1 x 1 x 0.6 m box, a hole of 0.2 m diameter.
pub fn small_doc() -> toml::Table {
    let mut doc = reference_doc();
    let g = doc["geometry"].as_table_mut().unwrap();
    g.insert(
        "size".into(),
        toml::Value::try_from(["1 m", "1 m", "0.6 m"]).unwrap(),
    );
    g.insert("borehole_diameter".into(), "0.2 m".into());
    g.insert(
        "open_hole".into(),
        toml::Value::try_from(["0.2 m", "0.4 m"]).unwrap(),
    );
    doc
}

/// A small case that meshes in well under a second.
pub fn small_case(dir: &Path) -> PathBuf {
    let mut doc = small_doc();
    let m = doc["mesh"].as_table_mut().unwrap();
    m.insert("far_edge".into(), "0.12 m".into());
    m.insert("wall_edge".into(), "0.0175 m".into());
    m.insert("grading_distance".into(), "0.2 m".into());
    write_case(dir, "small.toml", &doc)
}

/// A `[[schedule]]` stage of a case file.
pub fn stage(name: &str, rate: &str, duration: &str) -> toml::Value {
    let mut t = toml::Table::new();
    t.insert("name".into(), name.into());
    t.insert("rate".into(), rate.into());
    t.insert("duration".into(), duration.into());
    toml::Value::Table(t)
}

/// A run folder's `timeseries.csv`: its column names and its rows of numbers. Every
/// row must have as many numbers as the header has names.
pub fn timeseries(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let csv = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let header: Vec<String> = csv
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect();
    let rows = csv
        .lines()
        .skip(1)
        .map(|l| {
            let row: Vec<f64> = l
                .split(',')
                .map(|x| {
                    x.parse()
                        .unwrap_or_else(|_| panic!("not a number in {l:?}"))
                })
                .collect();
            assert_eq!(row.len(), header.len(), "a row of another length: {l:?}");
            row
        })
        .collect();
    assert!(csv.ends_with('\n'), "the last line is not ended");
    (header, rows)
}
