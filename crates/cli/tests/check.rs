//! `blockfrac check CASE` makes every check `mesh` and `run` make on a case before their
//! work: a case it passes does not fail on its inputs later, and a case it refuses fails
//! `mesh` or `run` with the same message.

use std::process::Output;

mod common;
use common::{blockfrac, reference_doc, root, set_key, small_doc, text, write_case};

/// The reference case as a table.
/// The error lines of a failed command (its stderr).
fn failure(out: &Output) -> String {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{}{err}", text(&out.stdout));
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// `check` on `case` fails, and `command` (`mesh` or `run`) into `dir` fails with the
/// same message and writes no folder: the message.
fn fails_alike(case: &std::path::Path, command: &str, dir: &std::path::Path) -> String {
    let checked = failure(&blockfrac(&["check", case.to_str().unwrap()]));
    let other = failure(&blockfrac(&[
        command,
        case.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert_eq!(other, checked);
    assert!(!dir.exists());
    checked
}

/// The reference case passes and prints the generator's estimate of its block count
/// (10 V / far_edge^3 = 93,750, to three figures), besides the lines it printed before.
#[test]
fn the_reference_case_passes_with_its_estimated_block_count() {
    let case = root().join("examples/paper_xlot.toml");
    let out = blockfrac(&["check", case.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(stdout.contains(": valid ("), "{stdout}");
    assert!(
        stdout.contains(
            "fracture growth: toughness, K_Ic = 1.50 MPa m^0.5 (E' = 21.33 GPa); \
             nucleation by strength\n"
        ),
        "{stdout}"
    );
    assert!(
        stdout
            .contains("mesh: built-in generator, about 93,800 blocks (its estimate; limit 5e7)\n"),
        "{stdout}"
    );
}

/// A far_edge of 0.01 m on the reference box (75 m3) gives an estimate of 7.5e8
/// tetrahedra, over the generator's limit of 5e7: `check` refuses it (exit 2, naming
/// `[mesh] far_edge`, the estimate and the limit), and `mesh` refuses it with the same
/// message before meshing, writing nothing.
#[test]
fn a_model_over_the_generators_limit_fails_check_as_it_fails_mesh() {
    let tmp = tempfile::tempdir().unwrap();
    let mut doc = reference_doc();
    set_key(&mut doc, "mesh", "far_edge", "0.01 m");
    set_key(&mut doc, "mesh", "wall_edge", "0.01 m");
    let case = write_case(tmp.path(), "fine.toml", &doc);

    let checked = fails_alike(&case, "mesh", &tmp.path().join("mesh"));
    assert!(
        checked.contains("[mesh] far_edge: ")
            && checked.contains("about 7.50e8 tetrahedra")
            && checked.contains("limit of 5e7"),
        "{checked}"
    );
}

/// A fracture energy, valid in a case file, is refused by `run`
/// (`SOFTENING_NOT_IN_RUN`), and so by `check`, with the same message; `run` creates no
/// run folder.
#[test]
fn a_fracture_energy_fails_check_as_it_fails_run() {
    let tmp = tempfile::tempdir().unwrap();
    let mut doc = reference_doc();
    set_key(&mut doc, "joints", "growth", "strength");
    set_key(&mut doc, "joints", "fracture_energy", "100 J/m2");
    let case = write_case(tmp.path(), "soft.toml", &doc);

    let checked = fails_alike(&case, "run", &tmp.path().join("run"));
    assert!(
        checked.starts_with(
            "error: [joints] fracture_energy: the softening law is not taken by `run`"
        ),
        "{checked}"
    );
}

/// A case naming a Gmsh file: `check` reads it and builds its block model, and prints
/// the counted blocks; a file that is not a usable mesh fails `check` naming `[mesh]
/// file`, as it fails `mesh`.
#[test]
fn a_gmsh_file_is_read_by_check() {
    let tmp = tempfile::tempdir().unwrap();
    let mut doc = small_doc();
    let msh = root().join("crates/mesh/tests/data/box_hole.msh");
    let mut mesh = toml::Table::new();
    mesh.insert("file".into(), msh.to_str().unwrap().into());
    doc.insert("mesh".into(), mesh.into());
    let case = write_case(tmp.path(), "gmsh.toml", &doc);
    let out = blockfrac(&["check", case.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        stdout.contains(&format!(
            "mesh: Gmsh file {}, 4,174 blocks\n",
            msh.display()
        )),
        "{stdout}"
    );

    // The right first line, nothing after it.
    let broken = tmp.path().join("broken.msh");
    std::fs::write(&broken, "$MeshFormat\n4.1 0 8\n").unwrap();
    let mut mesh = toml::Table::new();
    mesh.insert("file".into(), broken.to_str().unwrap().into());
    doc.insert("mesh".into(), mesh.into());
    let case = write_case(tmp.path(), "broken.toml", &doc);
    let checked = failure(&blockfrac(&["check", case.to_str().unwrap()]));
    assert!(checked.starts_with("error: [mesh] file: "), "{checked}");
    let dir = tmp.path().join("mesh");
    let meshed = failure(&blockfrac(&[
        "mesh",
        case.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert_eq!(meshed, checked);
}
