//! `blockfrac sweep`: bad sweep files refused before any case runs; results.csv the same
//! with one or two concurrent runs, after a SIGKILL and --resume, and (feature `mpi`)
//! over two MPI ranks; a failed case recorded without stopping the others.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_blockfrac")
}

fn blockfrac(args: &[&str]) -> Output {
    Command::new(exe()).args(args).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../sweep/tests/fixtures")
}

/// A sweep over the tiny case (about a second a run) in `dir`: 4 cases, one-at-a-time.
fn tiny_sweep(dir: &Path, extra: &str) -> PathBuf {
    std::fs::copy(fixtures().join("tiny.toml"), dir.join("tiny.toml")).unwrap();
    let path = dir.join("sweep.toml");
    std::fs::write(
        &path,
        format!(
            r#"title = "tiny"
base = "tiny.toml"
[[parameter]]
key = "stress.sigma_H"
values = ["38 MPa", "42 MPa"]
[[parameter]]
key = "schedule.rate"
values = ["0.03 L/s"]
{extra}"#
        ),
    )
    .unwrap();
    path
}

fn sweep(file: &Path, out: &Path, more: &[&str]) -> Output {
    let mut args = vec![
        "--quiet",
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(more);
    blockfrac(&args)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The rows of a CSV file (no quoted commas in these).
fn rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// Every bad fixture exits 2 with the key in the message, and writes nothing.
#[test]
fn bad_sweep_files_exit_2_naming_the_key_before_any_case_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let mut n = 0;
    for e in std::fs::read_dir(fixtures().join("bad")).unwrap() {
        let f = e.unwrap().path();
        let txt = read(&f);
        let key = txt
            .lines()
            .find_map(|l| l.strip_prefix("# expect-key: "))
            .unwrap();
        let out = tmp.path().join(format!("out{n}"));
        let o = sweep(&f, &out, &[]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", f.display());
        assert!(err.contains(&format!("{key}:")), "{}: {err}", f.display());
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{}: wrote {}", f.display(), out.display());
        n += 1;
    }
    assert!(n >= 15);
    // A missing sweep file, and a sweep folder that is in use.
    let o = sweep(Path::new("/nonexistent/sweep.toml"), tmp.path(), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("/nonexistent/sweep.toml"));
    let s = tiny_sweep(tmp.path(), "");
    let busy = tmp.path().join("busy");
    std::fs::create_dir_all(busy.join("x")).unwrap();
    let o = sweep(&s, &busy, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--resume"), "{}", text(&o.stderr));
}

/// One job, two jobs, and one job killed by SIGKILL after its first case and resumed:
/// the same results.csv byte for byte. The rows hold the swept inputs and outputs of
/// the runs (the peak pressure rises with the rate; Hubbert-Willis falls with sigma_H).
#[test]
fn results_are_the_same_with_one_or_two_jobs_and_after_a_kill_and_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let s = tiny_sweep(tmp.path(), "");
    let one = tmp.path().join("one");
    let o = sweep(&s, &one, &["--jobs", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let csv = read(&one.join("results.csv"));
    let r = rows(&csv);
    assert_eq!(r.len(), 5, "{csv}");
    let col = |name: &str| r[0].iter().position(|h| h == name).unwrap();
    let (sh, q, st) = (
        col("stress.sigma_H [Pa]"),
        col("schedule.rate [m3/s]"),
        col("status"),
    );
    let (peak, hw) = (col("peak_pressure [Pa]"), col("hubbert_willis [Pa]"));
    let num = |i: usize, c: usize| r[i][c].parse::<f64>().unwrap();
    let names: Vec<&str> = r[1..].iter().map(|x| x[0].as_str()).collect();
    assert_eq!(names, ["case-001", "case-002", "case-003", "case-004"]);
    assert_eq!(
        [num(1, sh), num(2, sh), num(3, sh), num(4, sh)],
        [40e6, 38e6, 42e6, 40e6]
    );
    assert!((num(4, q) - 3e-5).abs() < 1e-18);
    for row in &r[1..] {
        assert_eq!(row[st], "complete");
    }
    assert!(num(4, peak) > num(1, peak) + 1e6, "{csv}");
    assert!(num(2, hw) > num(1, hw) && num(1, hw) > num(3, hw), "{csv}");
    // Each case's own run folder.
    for c in names {
        let d = one.join("cases").join(c);
        assert_eq!(read(&d.join("status.txt")), "complete\n");
        assert!(d.join("summary.json").exists() && d.join("case.toml").exists());
    }
    for f in [
        "report.md",
        "timing.csv",
        "plots/tornado.png",
        "plots/stress_sigma_H.png",
    ] {
        assert!(one.join(f).exists(), "{f}");
    }
    assert!(!read(&one.join("results.csv")).contains("seconds"));

    let two = tmp.path().join("two");
    let o = sweep(&s, &two, &["--jobs", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(read(&two.join("results.csv")) == csv, "--jobs 2 differs");
    assert!(read(&two.join("report.md")) == read(&one.join("report.md")));

    // Killed after its first case, resumed.
    let killed = tmp.path().join("killed");
    let mut child = Command::new(exe())
        .args(["--quiet", "sweep", s.to_str().unwrap(), "--out"])
        .arg(&killed)
        .args(["--jobs", "1"])
        .spawn()
        .unwrap();
    let first = killed.join("cases/case-001/status.txt");
    let second = killed.join("cases/case-002");
    let t0 = Instant::now();
    while !(std::fs::read_to_string(&first).is_ok_and(|s| s == "complete\n")
        && second.join("pid").exists())
    {
        assert!(t0.elapsed() < Duration::from_secs(60), "no first case");
        assert!(child.try_wait().unwrap().is_none(), "the sweep ended early");
        std::thread::sleep(Duration::from_millis(5));
    }
    let pid = read(&second.join("pid"));
    child.kill().unwrap();
    child.wait().unwrap();
    // The run of the second case dies with its sweep.
    let proc_dir = Path::new("/proc").join(pid.trim());
    let t0 = Instant::now();
    while std::fs::read(proc_dir.join("cmdline")).is_ok_and(|c| text(&c).contains("case-002")) {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "the run outlived its sweep"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(!killed.join("results.csv").exists());
    let o = sweep(&s, &killed, &["--jobs", "1", "--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(read(&killed.join("results.csv")) == csv, "resumed differs");
    let timing = rows(&read(&killed.join("timing.csv")));
    assert_eq!(timing[1][2], "1", "case-001 was not kept: {timing:?}");
    assert_eq!(timing[2][2], "0");

    // A changed sweep file: the cases it changes run again, the others are kept.
    let s2 = tiny_sweep(tmp.path(), "");
    std::fs::write(&s2, read(&s2).replace("42 MPa", "43 MPa")).unwrap();
    let o = sweep(&s2, &killed, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let timing = rows(&read(&killed.join("timing.csv")));
    let kept: Vec<&str> = timing[1..].iter().map(|t| t[2].as_str()).collect();
    assert_eq!(kept, ["1", "1", "0", "1"]);
    let again = rows(&read(&killed.join("results.csv")));
    assert_eq!(again[3][sh], "43000000.0");
    assert_eq!(again[1], r[1]);
}

/// A case that fails when it runs (here the softening joint law, which `run` refuses)
/// is recorded as failed; the others complete; the sweep exits 1.
#[test]
fn a_failed_case_is_recorded_and_the_others_run() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::copy(fixtures().join("tiny.toml"), tmp.path().join("tiny.toml")).unwrap();
    let s = tmp.path().join("s.toml");
    std::fs::write(
        &s,
        r#"base = "tiny.toml"
design = "full-factorial"
[[parameter]]
key = "joints.fracture_energy"
values = ["100 J/m2"]
[[parameter]]
key = "schedule.rate"
values = ["0.02 L/s"]
[[parameter]]
key = "fluid.viscosity"
values = ["1 cP"]
"#,
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = sweep(&s, &out, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("1 of 1 cases failed"));
    let r = read(&out.join("results.csv"));
    assert!(r.contains("failed: the run exited with code 2"), "{r}");
    assert!(read(&out.join("cases/case-001/log.txt")).contains("fracture_energy"));

    // One failing case among good ones.
    std::fs::write(
        &s,
        r#"base = "tiny.toml"
[[parameter]]
key = "joints.fracture_energy"
base = "0 J/m2"
values = ["100 J/m2"]
[[parameter]]
key = "schedule.rate"
values = ["0.03 L/s"]
"#,
    )
    .unwrap();
    let out = tmp.path().join("out2");
    let o = sweep(&s, &out, &[]);
    assert_eq!(o.status.code(), Some(1));
    let r = rows(&read(&out.join("results.csv")));
    let st: Vec<&str> = r[1..].iter().map(|x| x[3].as_str()).collect();
    assert_eq!(st[0], "complete");
    assert!(st[1].starts_with("failed"), "{st:?}");
    assert_eq!(st[2], "complete");
}

/// Two MPI ranks give the local sweep's results.csv byte for byte.
#[cfg(feature = "mpi")]
#[test]
fn two_mpi_ranks_give_the_local_results() {
    let tmp = tempfile::tempdir().unwrap();
    let s = tiny_sweep(tmp.path(), "");
    let local = tmp.path().join("local");
    let o = sweep(&s, &local, &["--jobs", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let ranks = tmp.path().join("mpi");
    let o = Command::new("mpirun")
        .args(["--allow-run-as-root", "--oversubscribe", "-n", "2", exe()])
        .args(["sweep", s.to_str().unwrap(), "--out"])
        .arg(&ranks)
        .output()
        .expect("mpirun (Debian: openmpi-bin)");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    assert!(
        text(&o.stdout).contains("over 2 MPI ranks"),
        "{}",
        text(&o.stdout)
    );
    assert!(read(&ranks.join("results.csv")) == read(&local.join("results.csv")));
    assert!(read(&ranks.join("report.md")) == read(&local.join("report.md")));
}
