//! `blockfrac run` stopped by SIGTERM or SIGINT: it ends the step under way, writes its
//! checkpoint, says so in `status.txt` and exits 143 or 130; `run --resume` then ends
//! with the uninterrupted run's files, byte for byte. While it runs, the live
//! `timeseries.csv` is whole.

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

mod common;
use common::{blockfrac, set_key, small_doc, stage, text, timeseries, write_case};

/// The small case cut down to a 0.8 x 0.8 x 0.3 m box (open hole z in [0.1, 0.2] m)
/// with coarser blocks (0.15 m far, 0.0196 m at the wall: 32 segments around the
/// hole), about 2,800 blocks, and a schedule of cheap steps: 2 s at 0.02 L/s into a
/// 0.01 m3 well (about 4.4 MPa/s of wellbore storage, from 20 to about 29 MPa: short of
/// any joint failure, so every step is the linear one) and 1 s shut in; 41 steps.
fn stepped_case(dir: &Path) -> PathBuf {
    let mut doc = small_doc();
    let size = toml::Value::try_from(["0.8 m", "0.8 m", "0.3 m"]).unwrap();
    set_key(&mut doc, "geometry", "size", size);
    let open_hole = toml::Value::try_from(["0.1 m", "0.2 m"]).unwrap();
    set_key(&mut doc, "geometry", "open_hole", open_hole);
    set_key(&mut doc, "mesh", "far_edge", "0.15 m");
    set_key(&mut doc, "mesh", "wall_edge", "0.0196 m");
    set_key(&mut doc, "mesh", "grading_distance", "0.15 m");
    set_key(&mut doc, "wellbore", "system_volume", "0.01 m3");
    doc.insert(
        "schedule".into(),
        toml::Value::Array(vec![
            stage("injection", "0.02 L/s", "2 s"),
            stage("shut-in", "0 L/s", "1 s"),
        ]),
    );
    write_case(dir, "stepped.toml", &doc)
}

/// `blockfrac --threads 1 --quiet ARGS` started as a child, its stderr kept.
fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_blockfrac"))
        .args(["--threads", "1", "--quiet"])
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the blockfrac binary starts")
}

/// Send the signal `name` ("TERM", "INT") to `child`.
fn send(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args(["-s", name, &child.id().to_string()])
        .status()
        .expect("kill runs")
        .success();
    assert!(ok, "kill -s {name} failed");
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// Wait until `child` has written a checkpoint into `dir` (its `checkpoint.bin` is not
/// the one of `before`), polling every 20 ms; the child must still run then. The limit
/// (10 minutes) only keeps a hung run from hanging the test.
fn wait_for_checkpoint(child: &mut Child, dir: &Path, before: Option<SystemTime>) {
    let ck = dir.join("checkpoint.bin");
    let t0 = Instant::now();
    while modified(&ck) == before {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before its first checkpoint"
        );
        assert!(t0.elapsed() < Duration::from_secs(600), "no checkpoint");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before the signal"
    );
}

/// The stopped run's status line.
fn interrupted(dir: &Path) -> String {
    format!(
        "incomplete: interrupted (resume with blockfrac run --resume {})\n",
        dir.display()
    )
}

/// A run stopped by SIGTERM at its first checkpoint: while it ran, `timeseries.csv`
/// parsed (every row whole) and `status.txt` gave the simulated time; it exits 143,
/// says it was interrupted, keeps a checkpoint, its time series (no fewer rows than
/// seen while it ran) and `pressure.png`, and no summary. Resumed with a checkpoint
/// after every step and sent SIGINT twice at its first: the first stops it at the end
/// of its step (exit 130), the second may end it at once by the signal; either way the
/// folder resumes. The last resume ends with `timeseries.csv` and `summary.json` byte
/// for byte as the uninterrupted run's. The timing of the signals is not asserted,
/// only that the run was still going when each was sent.
#[test]
fn a_signal_stops_the_run_at_a_checkpoint_and_the_resume_ends_as_the_uninterrupted_run() {
    let tmp = tempfile::tempdir().unwrap();
    let case = stepped_case(tmp.path());
    let c = case.to_str().unwrap();
    let whole = tmp.path().join("whole");
    let out = blockfrac(&[
        "--threads",
        "1",
        "--quiet",
        "run",
        c,
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));

    let d = tmp.path().join("stopped");
    let dir = d.to_str().unwrap();
    let mut child = spawn(&["run", c, "--out", dir, "--checkpoint-every", "0"]);
    wait_for_checkpoint(&mut child, &d, None);
    let (_, live) = timeseries(&d);
    assert!(live.len() >= 2, "{} rows", live.len());
    let status = std::fs::read_to_string(d.join("status.txt")).unwrap();
    assert!(
        status.starts_with("incomplete: running at t = ") && status.ends_with(" s of 3.000 s\n"),
        "{status}"
    );
    send(&child, "TERM");
    let out = child.wait_with_output().unwrap();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{err}");
    assert!(err.contains("SIGTERM: stopped at t = "), "{err}");
    let line = interrupted(&d);
    let why = line.trim_end().strip_prefix("incomplete: ").unwrap();
    assert!(err.contains(&format!("error: {why}\n")), "{err}");
    assert_eq!(
        std::fs::read_to_string(d.join("status.txt")).unwrap(),
        interrupted(&d)
    );
    assert!(d.join("checkpoint.bin").exists());
    let (_, rows) = timeseries(&d);
    assert!(rows.len() >= live.len() && rows.len() >= 2);
    let png = std::fs::read(d.join("pressure.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    assert!(!d.join("summary.json").exists());

    let ck = d.join("checkpoint.bin");
    let mut child = spawn(&["run", "--resume", dir, "--checkpoint-every", "0"]);
    wait_for_checkpoint(&mut child, &d, modified(&ck));
    send(&child, "INT");
    send(&child, "INT");
    let ended = child.wait().unwrap();
    assert!(
        ended.code() == Some(130) || ended.signal() == Some(2),
        "{ended:?}"
    );
    if ended.code() == Some(130) {
        assert_eq!(
            std::fs::read_to_string(d.join("status.txt")).unwrap(),
            interrupted(&d)
        );
    }

    let out = blockfrac(&["--threads", "1", "--quiet", "run", "--resume", dir]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let status = std::fs::read_to_string(d.join("status.txt")).unwrap();
    assert_eq!(status, "complete\n");
    for f in ["timeseries.csv", "summary.json"] {
        let (a, b) = (
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(d.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs from the uninterrupted run's");
    }
}
