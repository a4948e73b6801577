//! The `blockfrac` binary end to end: exit codes, messages, files written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{
    blockfrac, root, set_key, small_case, small_doc, stage, text, timeseries, write_case,
};

#[test]
fn every_broken_case_fixture_exits_2_naming_the_key() {
    let dir = root().join("crates/case/tests/fixtures/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("fixture folder")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "only {} fixtures", files.len());
    for f in &files {
        let body = std::fs::read_to_string(f).unwrap();
        let expect = body
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect:"))
            .map(str::trim)
            .unwrap_or_else(|| panic!("{}: first line must be '# expect: <key>'", f.display()));
        let out = blockfrac(&["check", f.to_str().unwrap()]);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{}: {err}", f.display());
        assert!(
            err.contains(expect),
            "{}: message lacks {expect:?}: {err}",
            f.display()
        );
        assert!(!err.contains("panicked"), "{}: {err}", f.display());
    }
}

#[test]
fn the_reference_case_checks_clean() {
    let case = root().join("examples/paper_xlot.toml");
    let out = blockfrac(&["check", case.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("valid"));
}

/// `check` names how fractures grow: by strength without a toughness, by toughness once
/// `[rock] fracture_toughness` is given (in any toughness unit) unless `[joints] growth =
/// "strength"`; growth by toughness without a toughness, or with a fracture energy,
/// exits 2 naming the key.
#[test]
fn check_names_the_growth_criterion_and_refuses_toughness_without_k_ic() {
    let tmp = tempfile::tempdir().unwrap();
    let check = |doc: &toml::Table, name: &str| {
        let case = write_case(tmp.path(), name, doc);
        let out = blockfrac(&["check", case.to_str().unwrap()]);
        (out.status.code(), text(&out.stdout), text(&out.stderr))
    };
    let small = std::fs::read_to_string(small_case(tmp.path())).unwrap();
    let small: toml::Table = small.parse().unwrap();
    let strength_only = "fracture growth: strength only (the paper's criterion)\n";
    let reference = root().join("examples/paper_xlot.toml");
    let out = blockfrac(&["check", reference.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains(
            "fracture growth: toughness, K_Ic = 1.50 MPa m^0.5 (E' = 21.33 GPa); \
             nucleation by strength\n"
        ),
        "{}",
        text(&out.stdout)
    );

    // 1500 psi in^0.5 = 1.648 MPa m^0.5; E' of [rock] = 20 GPa / (1 - 0.25^2).
    let mut doc = small.clone();
    set_key(&mut doc, "rock", "fracture_toughness", "1500 psi in^0.5");
    let (code, stdout, stderr) = check(&doc, "toughness.toml");
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains(": valid ("), "{stdout}");
    assert!(
        stdout.contains(
            "fracture growth: toughness, K_Ic = 1.65 MPa m^0.5 (E' = 21.33 GPa); \
             nucleation by strength\n"
        ),
        "{stdout}"
    );
    set_key(&mut doc, "joints", "growth", "strength");
    let (code, stdout, stderr) = check(&doc, "strength.toml");
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains(strength_only), "{stdout}");

    let mut doc = small.clone();
    doc["rock"]
        .as_table_mut()
        .unwrap()
        .remove("fracture_toughness");
    set_key(&mut doc, "joints", "growth", "toughness");
    let (code, stdout, stderr) = check(&doc, "no_k_ic.toml");
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(
        stderr
            .contains("joints.growth: growth = \"toughness\" needs the rock's fracture toughness")
            && stderr.contains("[rock] fracture_toughness"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");

    let mut doc = small.clone();
    doc["joints"].as_table_mut().unwrap().remove("growth");
    set_key(&mut doc, "rock", "fracture_toughness", "1.5 MPa m^0.5");
    set_key(&mut doc, "joints", "fracture_energy", "100 J/m2");
    let (code, _, stderr) = check(&doc, "two_laws.toml");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("joints.fracture_energy") && stderr.contains("two growth laws"),
        "{stderr}"
    );
}

#[test]
fn a_missing_case_file_exits_2() {
    let out = blockfrac(&["check", "/nonexistent/case.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("/nonexistent/case.toml"));
}

#[test]
fn unknown_arguments_exit_2() {
    assert_eq!(blockfrac(&["frobnicate"]).status.code(), Some(2));
    assert_eq!(
        blockfrac(&["--threads", "0", "check", "x"]).status.code(),
        Some(2)
    );
}

/// A case with a fracture energy is refused (exit 2, naming the key, no run folder):
/// `run` does not take the softening law yet (`SOFTENING_NOT_IN_RUN`: the XLOT models'
/// blocks cannot resolve a cohesive zone).
#[test]
fn run_refuses_the_softening_law() {
    let tmp = tempfile::tempdir().unwrap();
    let small = small_case(tmp.path());
    let mut doc: toml::Table = std::fs::read_to_string(small).unwrap().parse().unwrap();
    set_key(&mut doc, "joints", "fracture_energy", "100 J/m2");
    let case = write_case(tmp.path(), "soft.toml", &doc);
    let dir = tmp.path().join("run");
    let out = run_into(&case, &dir);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("fracture_energy"),
        "{}",
        text(&out.stderr)
    );
    assert!(!dir.exists());
}

/// `blockfrac run CASE --out DIR`.
fn run_into(case: &std::path::Path, dir: &std::path::Path) -> std::process::Output {
    blockfrac(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ])
}

/// The CLI's small case (written into `dir`) as a table, with one injection stage of
/// 0.05 s.
fn short_small_case(dir: &std::path::Path) -> toml::Table {
    let small = small_case(dir);
    let mut doc: toml::Table = std::fs::read_to_string(small).unwrap().parse().unwrap();
    doc.insert(
        "schedule".into(),
        toml::Value::Array(vec![stage("injection", "0.02 L/s", "0.05 s")]),
    );
    doc
}

/// `[solver] threads` sets the worker threads of a run, and `--threads` overrides it;
/// `[solver] mechanics = "explicit"` is refused by `run` (exit 2, naming the key, no run
/// folder): `run` has no explicit solver.
#[test]
fn solver_threads_is_honoured_and_explicit_mechanics_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let mut doc = short_small_case(tmp.path());
    set_key(&mut doc, "solver", "threads", 1);
    let case = write_case(tmp.path(), "one_thread.toml", &doc);
    for (args, threads) in [(vec![], 1), (vec!["--threads", "2"], 2)] {
        let d = tmp.path().join(format!("run{threads}"));
        let mut all = args.clone();
        all.extend(["run", case.to_str().unwrap(), "--out", d.to_str().unwrap()]);
        let out = blockfrac(&all);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let stdout = text(&out.stdout);
        assert!(
            stdout.contains(&format!("worker threads: {threads}\n")),
            "{args:?}: {stdout}"
        );
        assert!(
            stdout.contains("fracture growth: toughness, K_Ic = 1.50 MPa m^0.5"),
            "{stdout}"
        );
    }
    set_key(&mut doc, "solver", "mechanics", "explicit");
    let case = write_case(tmp.path(), "explicit.toml", &doc);
    let d = tmp.path().join("explicit");
    let out = blockfrac(&["run", case.to_str().unwrap(), "--out", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("solver.mechanics"),
        "{}",
        text(&out.stderr)
    );
    assert!(!d.exists());
}

/// A short run with growth by toughness: the joints take `[rock]`'s K_Ic, and the start
/// of the run and its report say so.
#[test]
fn run_takes_growth_by_toughness() {
    let tmp = tempfile::tempdir().unwrap();
    let mut doc = short_small_case(tmp.path());
    set_key(&mut doc, "rock", "fracture_toughness", "1.5 MPa m^0.5");
    let case = write_case(tmp.path(), "toughness.toml", &doc);
    let dir = tmp.path().join("run");
    let out = run_into(&case, &dir);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    let line = "fracture growth: toughness, K_Ic = 1.50 MPa m^0.5 (E' = 21.33 GPa); \
                nucleation by strength";
    assert!(stdout.contains(&format!("{line}\n")), "{stdout}");
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains(line), "{report}");
}

/// Cell count of a VTU file, by Python meshio when available, else by counting the
/// connectivity in the XML (an independent reader either way: not the writer's code).
fn vtu_cells(path: &Path) -> usize {
    let py = Command::new("python3")
        .args([
            "-c",
            "import sys, meshio; m = meshio.read(sys.argv[1]); print(sum(len(c.data) for c in m.cells))",
            path.to_str().unwrap(),
        ])
        .output();
    match py {
        Ok(o) if o.status.success() => text(&o.stdout).trim().parse().unwrap(),
        _ => {
            eprintln!("meshio not available: counting cells from the XML header");
            let x = std::fs::read_to_string(path).unwrap();
            let i = x.find("NumberOfCells=\"").unwrap() + 15;
            x[i..].split('"').next().unwrap().parse().unwrap()
        }
    }
}

fn stat(stdout: &str, key: &str) -> usize {
    let words: Vec<&str> = stdout.split_whitespace().collect();
    let i = words
        .iter()
        .position(|w| *w == key)
        .unwrap_or_else(|| panic!("no {key} in {stdout}"));
    words[i + 1].parse().unwrap()
}

#[test]
fn mesh_writes_the_block_model_with_the_printed_counts() {
    let tmp = tempfile::tempdir().unwrap();
    let case = small_case(tmp.path());
    let out_dir = tmp.path().join("model");
    let out = blockfrac(&[
        "mesh",
        case.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--msh",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    let blocks = stat(&stdout, "blocks");
    let joints = stat(&stdout, "joints");
    let faces = stat(&stdout, "faces");
    assert!(blocks > 1000);
    assert_eq!(4 * blocks, 2 * joints + faces);
    assert_eq!(vtu_cells(&out_dir.join("blocks.vtu")), blocks);
    assert_eq!(vtu_cells(&out_dir.join("joints.vtu")), joints);
    assert_eq!(vtu_cells(&out_dir.join("boundary.vtu")), faces);
    for tag in [
        "xmin",
        "xmax",
        "ymin",
        "ymax",
        "zmin",
        "zmax",
        "open_hole",
        "cased_wall",
    ] {
        assert!(stdout.contains(tag), "{tag} missing from {stdout}");
    }
    // The exported mesh imports again with the same counts.
    let m = blockfrac_mesh::msh::read_msh(&out_dir.join("mesh.msh")).unwrap();
    assert_eq!(m.tets.len(), blocks);
    assert_eq!(m.boundary.len(), faces);
}

#[test]
fn mesh_is_deterministic_across_runs_and_thread_counts() {
    let tmp = tempfile::tempdir().unwrap();
    let case = small_case(tmp.path());
    let mut files = Vec::new();
    for (i, threads) in ["1", "2"].iter().enumerate() {
        let d = tmp.path().join(format!("m{i}"));
        let out = blockfrac(&[
            "--threads",
            threads,
            "mesh",
            case.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
            "--msh",
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        files.push(d);
    }
    for f in ["blocks.vtu", "joints.vtu", "boundary.vtu", "mesh.msh"] {
        let a = std::fs::read(files[0].join(f)).unwrap();
        let b = std::fs::read(files[1].join(f)).unwrap();
        assert!(a == b, "{f} differs between runs");
    }
}

#[test]
fn mesh_reads_a_gmsh_file_named_in_the_case() {
    let tmp = tempfile::tempdir().unwrap();
    let mut doc = small_doc();
    let msh = root().join("crates/mesh/tests/data/box_hole.msh");
    let mut mesh = toml::Table::new();
    mesh.insert("file".into(), msh.to_str().unwrap().into());
    doc.insert("mesh".into(), mesh.into());
    let case = write_case(tmp.path(), "gmsh.toml", &doc);
    let d = tmp.path().join("out");
    let out = blockfrac(&["mesh", case.to_str().unwrap(), "--out", d.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("Gmsh file"));
    assert_eq!(stat(&stdout, "blocks"), 4174);
}

/// A short coupled XLOT on the small case: one fast injection up to just short of
/// breakdown and a shut-in. The run completes, writes its folder (VTU at t = 0 with the printed block
/// count), keeps the volume balance to 1e-6 of the injected volume at every step, and
/// joints fail in tension; an existing folder is not written over without --force.
#[test]
fn run_is_the_coupled_xlot_and_writes_its_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let small = small_case(tmp.path());
    let mut doc: toml::Table = std::fs::read_to_string(small).unwrap().parse().unwrap();
    set_key(&mut doc, "wellbore", "system_volume", "0.01 m3");
    // An open hole of 1.5 diameters (a shorter one breaks down later).
    doc["geometry"].as_table_mut().unwrap().insert(
        "open_hole".into(),
        toml::Value::try_from(["0.15 m", "0.45 m"]).unwrap(),
    );
    doc.insert(
        "schedule".into(),
        toml::Value::Array(vec![
            stage("injection", "0.02 L/s", "3.5 s"),
            stage("shut-in", "0 L/s", "4.5 s"),
        ]),
    );
    set_key(&mut doc, "output", "vtu_interval", "4 s");
    // Carter leak-off from the joints that fail and open (the reference C_L).
    set_key(&mut doc, "fluid", "leak_off_coefficient", "3e-6 m/s^0.5");
    let case = write_case(tmp.path(), "short.toml", &doc);
    let d = tmp.path().join("run");
    let out = run_case(&case, &d, "2");
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let status = std::fs::read_to_string(d.join("status.txt")).unwrap();
    assert!(status.starts_with("complete"), "{status}");
    let stdout = text(&out.stdout);
    let blocks = stat(&stdout, "model:");
    assert_eq!(vtu_cells(&d.join("blocks_0000.vtu")), blocks);
    for f in [
        "summary.json",
        "report.md",
        "pressure.png",
        "record.png",
        "fracture.png",
        "blocks.pvd",
        "joints.pvd",
    ] {
        assert!(d.join(f).exists(), "{f} missing");
    }
    // The record's plots, as `blockfrac xlot --out` draws a field record's, in the report.
    let report = std::fs::read_to_string(d.join("report.md")).unwrap();
    assert!(report.contains("![record.png](record.png)"), "{report}");
    assert!(report.contains("![fracture.png](fracture.png)"), "{report}");
    let csv = std::fs::read_to_string(d.join("timeseries.csv")).unwrap();
    let (header, rows) = timeseries(&d);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert!(rows.len() > 10);
    for r in &rows {
        assert!(
            r[col("balance_error")] <= 1e-6,
            "balance {}",
            r[col("balance_error")]
        );
    }
    let last = rows.last().unwrap();
    assert!((last[col("time_s")] - 8.0).abs() < 1e-9);
    // The volume leaked off, the balance's last column, never decreases.
    let leaked: Vec<f64> = rows.iter().map(|r| r[col("leaked_m3")]).collect();
    eprintln!("leaked off by the end: {:.3e} m3", leaked[leaked.len() - 1]);
    assert!(leaked[0] == 0.0 && leaked.windows(2).all(|w| w[1] >= w[0]));
    // The summary and the report give the run's last leaked volume.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    let end = leaked[leaked.len() - 1];
    let in_summary = summary["leaked_m3"].as_f64().unwrap();
    assert!(
        (in_summary - end).abs() <= 1e-12 * end.abs().max(1e-30),
        "{in_summary} against {end}"
    );
    assert!(report.contains("leaked off into the rock"), "{report}");
    // The report says whether, and when first, the fracture reached an outer face.
    let said = reached_sentence(&header, &rows);
    assert!(report.contains(&said), "{said}: {report}");
    // 3.5 s at 4.4 MPa/s: 35.4 MPa, short of the breakdown (about 36.5 MPa) but past
    // the first isolated joint failures at the wall (a full breakdown makes this test
    // take minutes: see the coupling tests for that).
    assert!(
        last[col("failed_tension")] > 0.0,
        "no joint failed in tension"
    );
    let again = blockfrac(&["run", case.to_str().unwrap(), "--out", d.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(2));
    assert!(text(&again.stderr).contains("--force"));
    // Nothing to resume in a complete run, or in a folder without a checkpoint.
    let done = blockfrac(&["run", "--resume", d.to_str().unwrap()]);
    assert_eq!(done.status.code(), Some(2));
    assert!(
        text(&done.stderr).contains("complete"),
        "{}",
        text(&done.stderr)
    );
    assert!(!d.join("checkpoint.bin").exists());
    let none = blockfrac(&["run", "--resume", tmp.path().to_str().unwrap()]);
    assert_eq!(none.status.code(), Some(2));
    assert!(text(&none.stderr).contains("no checkpoint"));
    // Determinism and resume: the same run on one thread, killed (SIGKILL) at three
    // moments and resumed each time, gives the same time series and summary, byte for
    // byte (joints failed included).
    let d1 = tmp.path().join("run1");
    let summary = std::fs::read(d.join("summary.json")).unwrap();
    killed_and_resumed(&case, &d1);
    let csv1 = std::fs::read_to_string(d1.join("timeseries.csv")).unwrap();
    assert!(
        csv1 == csv,
        "timeseries.csv differs: 2 threads, against 1 thread killed and resumed"
    );
    assert!(
        std::fs::read(d1.join("summary.json")).unwrap() == summary,
        "summary.json differs: 2 threads, against 1 thread killed and resumed"
    );
}

/// `blockfrac --threads threads run case --out dir`.
fn run_case(case: &Path, dir: &Path, threads: &str) -> std::process::Output {
    blockfrac(&[
        "--threads",
        threads,
        "run",
        case.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ])
}

/// What report.md says of the outer faces for the run whose `timeseries.csv` is
/// `header` and `rows`: when the fracture first reached one, or that it reached none.
fn reached_sentence(header: &[String], rows: &[Vec<f64>]) -> String {
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    match rows.iter().find(|r| r[col("reached_boundary")] == 1.0) {
        Some(r) => format!(
            "The fracture reached an outer face of the model at t = {:.2} s",
            r[col("time_s")]
        ),
        None => "The fracture reached no outer face of the model.".to_string(),
    }
}

/// Run `case` through the binary on `threads` threads into `dir`: it must complete, its
/// volume balance within 1e-6 at every step. Returns `timeseries.csv`'s header and rows.
fn completed_run(case: &Path, dir: &Path, threads: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let out = run_case(case, dir, threads);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let status = std::fs::read_to_string(dir.join("status.txt")).unwrap();
    assert!(status.starts_with("complete"), "{status}");
    let (header, rows) = timeseries(dir);
    let balance = header.iter().position(|h| h == "balance_error").unwrap();
    assert!(rows.iter().all(|r| r[balance] <= 1e-6));
    (header, rows)
}

/// The sensitivity base case (`examples/sensitivity/base.toml`: the reference case in a
/// 12,160-block model, injected past its breakdown, to t = 4.5 s) with a shut-in of
/// `duration` added, run through the binary on two threads: it completes, the volume
/// balance holds at every step, and it ends at `4.5 s + duration`. Returns the well
/// pressure at the shut-in and at the end (Pa) and the fracture joints at the end.
fn shut_in_run(duration: &str, seconds: f64) -> (f64, f64, f64) {
    let tmp = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(root().join("examples/sensitivity/base.toml")).unwrap();
    let mut doc: toml::Table = base.parse().unwrap();
    doc["schedule"]
        .as_array_mut()
        .unwrap()
        .push(stage("shut-in", "0 L/s", duration));
    let case = write_case(tmp.path(), "shut_in.toml", &doc);
    let d = tmp.path().join("run");
    let (header, rows) = completed_run(&case, &d, "2");
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let p_si = rows
        .iter()
        .rfind(|r| r[col("time_s")] <= 4.5 + 1e-9)
        .unwrap()[col("well_pressure_Pa")];
    let last = rows.last().unwrap();
    assert!((last[col("time_s")] - (4.5 + seconds)).abs() < 1e-9);
    let (p, joints) = (last[col("well_pressure_Pa")], last[col("fracture_joints")]);
    println!(
        "shut-in of {duration}: {:.3} MPa at the shut-in, {:.3} MPa at its end, {joints} fracture joints",
        p_si / 1e6,
        p / 1e6,
    );
    (p_si, p, joints)
}

/// [`shut_in_run`] with a 2 s shut-in: the well pressure falls from the shut-in to
/// within 10 % of sigma_h = 30 MPa. Before the joint failure waited for the contacts
/// (`mech::fracture`, "Contact first") this run stopped at t = 4.5938 s, in the
/// shut-in's fourth step, its failure not settling in 60 passes after 6 step cuts.
/// Minutes (measured 546 s on two threads with the held joints frictionless, sharing
/// the machine with other tests): `--ignored`.
#[test]
#[ignore]
fn a_shut_in_after_breakdown_runs_through() {
    let (p_si, p, joints) = shut_in_run("2 s", 2.0);
    assert!(
        p < p_si && (p / 30e6 - 1.0).abs() <= 0.1,
        "{p} Pa after {p_si} Pa"
    );
    assert!(joints > 0.0);
}

/// [`shut_in_run`] with a 0.3 s shut-in, whose last step (t = 4.7968 to 4.8 s) did not
/// settle, after 6 cuts, while the joints held closed by the flip limit kept their
/// stick springs (`mech::fracture`, "Held joints"; with them frictionless it completes,
/// measured 194 s on two threads, 37.38 MPa at the shut-in and 32.83 MPa at its end).
/// Minutes: `--ignored`.
#[test]
#[ignore]
fn a_short_shut_in_runs_through() {
    let (p_si, p, joints) = shut_in_run("0.3 s", 0.3);
    assert!(p < p_si, "{p} Pa after {p_si} Pa");
    assert!(joints > 0.0);
}

/// A fracture that reaches the drained outer faces does not stop a run: the
/// sensitivity base case (12,160 blocks, a 1 x 1 x 0.6 m box) with growth by toughness
/// (K_Ic = 1.5 MPa m^0.5), Carter leak-off (3e-6 m/s^0.5), a 5 L well and 0.02 L/s for
/// 8 s, then a 20 s shut-in, run through the binary on one thread. The fracture reaches
/// the faces about 0.3 s after the breakdown; the run completes its schedule, the volume
/// balance holds at every step, `timeseries.csv` marks `reached_boundary` and the report
/// says when. Minutes (measured 6 minutes beside a test suite): `--ignored`.
#[test]
#[ignore]
fn a_fracture_that_reaches_the_drained_faces_runs_to_the_end() {
    let tmp = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(root().join("examples/sensitivity/base.toml")).unwrap();
    let mut doc: toml::Table = base.parse().unwrap();
    set_key(&mut doc, "rock", "fracture_toughness", "1.5 MPa m^0.5");
    set_key(&mut doc, "joints", "growth", "toughness");
    set_key(&mut doc, "fluid", "leak_off_coefficient", "3e-6 m/s^0.5");
    set_key(&mut doc, "wellbore", "system_volume", "0.005 m3");
    doc.insert(
        "schedule".into(),
        toml::Value::Array(vec![
            stage("injection", "0.02 L/s", "8 s"),
            stage("shut-in", "0 L/s", "20 s"),
        ]),
    );
    let case = write_case(tmp.path(), "to_the_faces.toml", &doc);
    let d = tmp.path().join("run");
    let (header, rows) = completed_run(&case, &d, "1");
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert!((rows.last().unwrap()[col("time_s")] - 28.0).abs() < 1e-9);
    assert!(
        rows.iter().any(|r| r[col("reached_boundary")] == 1.0),
        "the fracture reaches a face"
    );
    let report = std::fs::read_to_string(d.join("report.md")).unwrap();
    let said = reached_sentence(&header, &rows);
    assert!(report.contains(&said), "{said}: {report}");
}

fn modified(path: &Path) -> Option<std::time::SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// Run `case` into `dir` on one thread with a checkpoint after every step, kill it with
/// SIGKILL three times (at the first checkpoint; then once the resumed run has written
/// a checkpoint of its own, and 1 s and 2 s later) and resume it each time; the last
/// resume runs to the end. A resume of a changed case file is refused.
fn killed_and_resumed(case: &Path, dir: &Path) {
    let exe = env!("CARGO_BIN_EXE_blockfrac");
    let ck = dir.join("checkpoint.bin");
    let spawn = |args: &[&str]| {
        Command::new(exe)
            .args(["--threads", "1", "--quiet"])
            .args(args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap()
    };
    let resume = [
        "run",
        "--resume",
        dir.to_str().unwrap(),
        "--checkpoint-every",
        "0",
    ];
    let mut child = spawn(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--checkpoint-every",
        "0",
    ]);
    for k in 0..3 {
        // A checkpoint written by this process (the folder's last one predates it).
        let before = modified(&ck);
        while modified(&ck) == before {
            assert!(
                child.try_wait().unwrap().is_none(),
                "the run ended before kill {k}"
            );
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        std::thread::sleep(std::time::Duration::from_millis(1000 * k as u64));
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before kill {k}"
        );
        child.kill().unwrap();
        child.wait().unwrap();
        let status = std::fs::read_to_string(dir.join("status.txt")).unwrap();
        assert!(status.starts_with("incomplete"), "{status}");
        if k == 0 {
            let original = std::fs::read_to_string(case).unwrap();
            std::fs::write(case, format!("{original}\n# edited\n")).unwrap();
            let changed = blockfrac(&resume);
            assert_eq!(changed.status.code(), Some(2));
            assert!(text(&changed.stderr).contains("case file changed"));
            std::fs::write(case, original).unwrap();
        }
        child = spawn(&resume);
    }
    assert!(child.wait().unwrap().success(), "the last resume failed");
    let status = std::fs::read_to_string(dir.join("status.txt")).unwrap();
    assert!(status.starts_with("complete"), "{status}");
}

/// `blockfrac run --flow-only CASE --out DIR`, which must succeed.
fn flow_only(case: &Path, dir: &Path) {
    let out = blockfrac(&[
        "run",
        "--flow-only",
        case.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
}

/// Flow only, crack_flow on and no joint broken: the well stores alone, so the pressure
/// rises as dp/dt = Q K_f / V_w (wellbore storage) and holds in the shut-ins.
#[test]
fn flow_only_with_sealed_joints_is_wellbore_storage() {
    let tmp = tempfile::tempdir().unwrap();
    let case = small_case(tmp.path());
    let d = tmp.path().join("flow");
    flow_only(&case, &d);
    let csv = std::fs::read_to_string(d.join("timeseries.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // The reference schedule: 0.02 L/s for 30 s, shut-in 180 s, 0.02 L/s for 15 s,
    // shut-in 180 s; K_f = 2.2 GPa, V_w = 0.05 m3, P0 = 20 MPa.
    let injected = |t: f64| 0.02e-3 * (t.min(30.0) + (t - 210.0).clamp(0.0, 15.0));
    for r in &rows {
        let (t, p) = (r[0], r[2]);
        let want = 20e6 + injected(t) * 2.2e9 / 0.05;
        assert!(((p - want) / want).abs() < 1e-9, "t = {t}: {p} vs {want}");
        assert!(r[8].abs() < 1e-9, "balance error {}", r[8]);
    }
    assert!((rows.last().unwrap()[0] - 405.0).abs() < 1e-9);
}

/// A run into a full disk (simulated by a file-size limit, `ulimit -f`, with SIGXFSZ
/// ignored so that a write beyond it fails with EFBIG as on a full disk) stops with exit
/// code 1 and a message naming the file and the reason, marks the folder incomplete with
/// that reason, leaves no temporary file, and does not damage what the folder held: the
/// `timeseries.csv` of an earlier run in it (flow only) is unchanged, byte for byte,
/// because every output is replaced atomically.
#[test]
fn a_run_into_a_full_disk_fails_cleanly_and_keeps_earlier_results() {
    let tmp = tempfile::tempdir().unwrap();
    let case = small_case(tmp.path());
    let d = tmp.path().join("run");
    flow_only(&case, &d);
    let earlier = std::fs::read(d.join("timeseries.csv")).unwrap();
    // 100 blocks of 512 or 1024 bytes (the shell's unit): the status file fits, a VTU of
    // the 13k-block model (megabytes) does not.
    let script = format!(
        "trap '' XFSZ; ulimit -f 100; exec '{}' --quiet run '{}' --out '{}' --force",
        env!("CARGO_BIN_EXE_blockfrac"),
        case.display(),
        d.display()
    );
    let out = Command::new("sh").args(["-c", &script]).output().unwrap();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("File too large"), "{err}");
    assert!(
        err.contains(d.to_str().unwrap()),
        "the message names the file: {err}"
    );
    let status = std::fs::read_to_string(d.join("status.txt")).unwrap();
    assert!(
        status.starts_with("incomplete:") && status.contains("File too large"),
        "{status}"
    );
    assert_eq!(std::fs::read(d.join("timeseries.csv")).unwrap(), earlier);
    let leftovers: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// A run into a read-only output folder exits 1 with a message naming the path and the
/// reason, and leaves the folder's earlier results (a flow-only run) byte for byte; a
/// new run folder under a read-only folder is refused the same way. Root can write
/// anywhere, so as root the runs are made as `nobody` (`setpriv`); otherwise the folders
/// are made read-only (0555).
#[test]
fn a_run_into_a_read_only_folder_fails_cleanly_and_keeps_earlier_results() {
    use std::os::unix::fs::PermissionsExt;
    let mode =
        |p: &Path, m: u32| std::fs::set_permissions(p, std::fs::Permissions::from_mode(m)).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    mode(tmp.path(), 0o755);
    let case = small_case(tmp.path());
    mode(&case, 0o644);
    let d = tmp.path().join("run");
    flow_only(&case, &d);
    let files = ["status.txt", "timeseries.csv"];
    let earlier: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(d.join(f)).unwrap())
        .collect();
    let root = text(&Command::new("id").arg("-u").output().unwrap().stdout).trim() == "0";
    for f in files {
        mode(&d.join(f), 0o644);
    }
    // `nobody` may not reach the build folder (a checkout under /root): a copy beside.
    let bin = tmp.path().join("blockfrac");
    std::fs::copy(env!("CARGO_BIN_EXE_blockfrac"), &bin).unwrap();
    mode(&bin, 0o755);
    mode(&d, 0o555);
    mode(tmp.path(), 0o555);
    let run = |args: &[&str]| -> Output {
        if root {
            Command::new("setpriv")
                .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
                .arg(&bin)
                .args(args)
                .output()
                .expect("setpriv runs (util-linux)")
        } else {
            Command::new(&bin).args(args).output().unwrap()
        }
    };
    let c = case.to_str().unwrap();
    let over = run(&["--quiet", "run", c, "--out", d.to_str().unwrap(), "--force"]);
    let fresh_dir = tmp.path().join("new");
    let fresh = run(&["--quiet", "run", c, "--out", fresh_dir.to_str().unwrap()]);
    mode(tmp.path(), 0o755);
    mode(&d, 0o755);
    let err = text(&over.stderr);
    assert_eq!(over.status.code(), Some(1), "{err}");
    assert!(
        err.contains("Permission denied") && err.contains(d.to_str().unwrap()),
        "{err}"
    );
    for (f, e) in files.iter().zip(&earlier) {
        assert_eq!(&std::fs::read(d.join(f)).unwrap(), e, "{f} changed");
    }
    let err = text(&fresh.stderr);
    assert_eq!(fresh.status.code(), Some(1), "{err}");
    assert!(
        err.contains("Permission denied") && err.contains(fresh_dir.to_str().unwrap()),
        "{err}"
    );
    assert!(!fresh_dir.exists());
}

/// A number of a TOML table, `table.key`.
fn num(doc: &toml::Table, table: &str, key: &str) -> f64 {
    doc[table][key]
        .as_float()
        .unwrap_or_else(|| panic!("{table}.{key} is not a float"))
}

/// `blockfrac calibrate` on the reference case writes the fragment, the report and the
/// curves, and its result is what `examples/paper_xlot.toml` holds (the example uses the
/// calibrated parameters; the calibration is deterministic, so to 1e-9).
#[test]
fn calibrate_gives_the_parameters_the_reference_case_holds() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("cal");
    let out = blockfrac(&["calibrate", "--out", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let fragment: toml::Table = std::fs::read_to_string(d.join("calibration.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let example: toml::Table = std::fs::read_to_string(root().join("examples/paper_xlot.toml"))
        .unwrap()
        .parse()
        .unwrap();
    for (t, k) in [
        ("blocks", "youngs_modulus"),
        ("blocks", "poisson_ratio"),
        ("joints", "tensile_strength"),
        ("joints", "normal_stiffness_ratio"),
        ("joints", "shear_stiffness_ratio"),
    ] {
        let (a, b) = (num(&fragment, t, k), num(&example, t, k));
        assert!(
            (a / b - 1.0).abs() < 1e-9,
            "{t}.{k}: calibrated {a}, example {b}"
        );
    }
    let report = std::fs::read_to_string(d.join("report.md")).unwrap();
    assert!(report.contains("| E, GPa | 20.0000 |"), "{report}");
    let png = std::fs::read(d.join("stress_strain.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000);
    let curve = std::fs::read_to_string(d.join("stress_strain.csv")).unwrap();
    assert!(
        curve
            .lines()
            .filter(|l| l.starts_with("direct_tension"))
            .count()
            > 3
    );
    // The folder exists now: a second call without --force is refused.
    let again = blockfrac(&["calibrate", "--out", d.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(2));
}

/// `joints.calibrate = true`: the first run calibrates and caches, the second reads the
/// cache (same inputs), a changed target calibrates again.
#[test]
fn calibrate_true_is_cached_by_its_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    let small = small_case(tmp.path());
    let mut doc: toml::Table = std::fs::read_to_string(small).unwrap().parse().unwrap();
    let j = doc["joints"].as_table_mut().unwrap();
    j.remove("normal_stiffness_ratio");
    j.remove("shear_stiffness_ratio");
    j.remove("tensile_strength");
    j.insert("calibrate".into(), true.into());
    doc.remove("blocks");
    let case = write_case(tmp.path(), "cal.toml", &doc);
    let cache = tmp.path().join("cache");
    let run = |out_name: &str, case: &Path| {
        Command::new(env!("CARGO_BIN_EXE_blockfrac"))
            .args(["run", "--flow-only", case.to_str().unwrap(), "--out"])
            .arg(tmp.path().join(out_name))
            .env("BLOCKFRAC_CACHE", &cache)
            .output()
            .unwrap()
    };
    let first = run("a", &case);
    assert_eq!(first.status.code(), Some(0), "{}", text(&first.stderr));
    assert!(text(&first.stdout).contains("virtual laboratory tests"));
    let second = run("b", &case);
    assert_eq!(second.status.code(), Some(0), "{}", text(&second.stderr));
    let s = text(&second.stdout);
    assert!(
        s.contains("cached result") && !s.contains("virtual laboratory"),
        "{s}"
    );
    set_key(&mut doc, "rock", "tensile_strength", "4 MPa");
    let changed = write_case(tmp.path(), "cal2.toml", &doc);
    let third = run("c", &changed);
    assert!(text(&third.stdout).contains("virtual laboratory tests"));
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 2);
}
