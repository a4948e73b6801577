//! `blockfrac sweep SWEEP --out DIR [--jobs N] [--threads-per-run K] [--resume]`: a
//! sensitivity study (`blockfrac_sweep`).
//!
//! Every case is generated and validated before any runs (a bad sweep file exits 2 with
//! nothing written). Each case runs as a child process of this same binary,
//! `blockfrac --threads K --quiet run DIR/cases/<case>/case.toml --out DIR/cases/<case>
//! --force`, its output in `log.txt` beside it: a case that fails or crashes is recorded
//! as failed and the others go on. At most `--jobs` run at once (default: the cores
//! divided by `--threads-per-run`, default 1). A child exits when the sweep that started
//! it dies (it watches its parent process), so a killed sweep leaves no run behind.
//!
//! `--resume` keeps the cases whose folder says `complete` and whose case file is the
//! one this sweep generates (comment lines aside); a case with a checkpoint continues from it (`run --resume`),
//! the others run again from the start.
//!
//! With the `mpi` feature, under `mpirun -n N`, the cases are dealt to the ranks by
//! index (case i to rank i mod N; each rank runs its own with `--jobs` at once, default
//! 1), and rank 0 gathers the results (bit for bit) and writes `results.csv`,
//! `timing.csv`, `report.md` and `plots/`: the same files, byte for byte, as a local
//! sweep's.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use blockfrac_sweep::{generate, CaseResult, GeneratedCase, Sweep};

use super::{write_text, CliError, Console};

/// Set in a case run's environment to the sweep's process id: the run exits when its
/// parent is no longer that process.
pub const PARENT_ENV: &str = "BLOCKFRAC_SWEEP_PARENT";

/// In a run started by a sweep: exit (code 3) as soon as the sweep that started it
/// (`sweep_pid`, from [`PARENT_ENV`]) has died, and at once if it died before this run
/// got here (the process is then re-parented). Files are written atomically, so this
/// leaves the run folder as a kill would: `status.txt` says `incomplete`.
pub fn exit_with_parent(sweep_pid: &std::ffi::OsStr) {
    let Some(parent) = sweep_pid.to_str().and_then(|s| s.parse::<u32>().ok()) else {
        return;
    };
    let orphan = move || std::os::unix::process::parent_id() != parent;
    if orphan() {
        std::process::exit(3);
    }
    std::thread::spawn(move || loop {
        std::thread::sleep(Duration::from_millis(100));
        if orphan() {
            std::process::exit(3);
        }
    });
}

/// What `blockfrac sweep` is asked to do.
pub struct SweepArgs<'a> {
    /// The sweep file.
    pub sweep: &'a Path,
    /// The sweep's folder.
    pub out: &'a Path,
    /// Concurrent runs (per rank under MPI).
    pub jobs: Option<usize>,
    /// Threads of each run.
    pub threads_per_run: Option<usize>,
    /// Keep the finished cases of an earlier sweep in `out` and run the rest.
    pub resume: bool,
}

/// The ranks a sweep is spread over: one (local) or an MPI world.
struct Ranks {
    rank: usize,
    size: usize,
    #[cfg(feature = "mpi")]
    world: Option<mpi::topology::SimpleCommunicator>,
    // Finalizes MPI when dropped, after the world.
    #[cfg(feature = "mpi")]
    _universe: Option<mpi::environment::Universe>,
}

impl Ranks {
    /// MPI when built with it and started by an MPI launcher; otherwise one rank.
    fn new() -> Result<Ranks, CliError> {
        #[cfg(feature = "mpi")]
        {
            use mpi::traits::Communicator;
            let launched = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"]
                .iter()
                .any(|v| std::env::var_os(v).is_some());
            if launched {
                let universe = mpi::initialize()
                    .ok_or_else(|| CliError::Failed("MPI could not be initialised".into()))?;
                let world = universe.world();
                let (rank, size) = (world.rank(), world.size());
                return Ok(Ranks {
                    rank: usize::try_from(rank).unwrap_or(0),
                    size: usize::try_from(size).unwrap_or(1),
                    world: Some(world),
                    _universe: Some(universe),
                });
            }
        }
        #[cfg(not(feature = "mpi"))]
        {
            // Started by mpirun without MPI built in: every process would run every case
            // in the same folder.
            let size = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE"]
                .iter()
                .find_map(|v| std::env::var(v).ok()?.parse::<usize>().ok());
            if size.is_some_and(|n| n > 1) {
                return Err(CliError::Input(
                    "started by an MPI launcher, but this blockfrac is built without MPI: build it with --features mpi".into(),
                ));
            }
        }
        Ok(Ranks {
            rank: 0,
            size: 1,
            #[cfg(feature = "mpi")]
            world: None,
            #[cfg(feature = "mpi")]
            _universe: None,
        })
    }

    fn barrier(&self) {
        #[cfg(feature = "mpi")]
        if let Some(w) = &self.world {
            use mpi::collective::CommunicatorCollectives;
            w.barrier();
        }
    }

    /// Every rank's bytes on rank 0, in rank order (`None` on the other ranks).
    fn gather(&self, mine: Vec<u8>) -> Option<Vec<Vec<u8>>> {
        #[cfg(feature = "mpi")]
        if let Some(w) = &self.world {
            use mpi::traits::{Communicator, Destination, Source};
            if self.rank == 0 {
                let mut all = vec![mine];
                for r in 1..self.size {
                    let (bytes, _) = w
                        .process_at_rank(i32::try_from(r).unwrap_or(i32::MAX))
                        .receive_vec::<u8>();
                    all.push(bytes);
                }
                return Some(all);
            }
            w.process_at_rank(0).send(&mine[..]);
            return None;
        }
        Some(vec![mine])
    }
}

/// Run a sweep.
pub fn run(args: &SweepArgs, out: &Console) -> Result<(), CliError> {
    let input = |e: blockfrac_sweep::SweepError| {
        if e.is_input() {
            CliError::Input(e.to_string())
        } else {
            CliError::Failed(e.to_string())
        }
    };
    let sweep = blockfrac_sweep::load(args.sweep).map_err(input)?;
    let cases = generate(&sweep).map_err(input)?;
    if args.jobs == Some(0) || args.threads_per_run == Some(0) {
        return Err(CliError::Input(
            "--jobs and --threads-per-run must be at least 1".into(),
        ));
    }
    let ranks = Ranks::new()?;
    let out_dir = std::path::absolute(args.out).unwrap_or_else(|_| args.out.to_path_buf());
    let occupied = std::fs::read_dir(&out_dir).is_ok_and(|mut d| d.next().is_some());
    if occupied && !args.resume {
        return Err(CliError::Input(format!(
            "{} exists and is not empty: pass --resume to go on with the sweep in it, or choose another --out",
            out_dir.display()
        )));
    }
    // Every rank has looked at the folder before any writes into it.
    ranks.barrier();
    let cases_dir = out_dir.join("cases");
    let made = std::fs::create_dir_all(&cases_dir)
        .map_err(|e| format!("cannot create {}: {e}", cases_dir.display()));
    let threads = args.threads_per_run.unwrap_or(1);
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let jobs = args.jobs.unwrap_or(if ranks.size > 1 {
        1
    } else {
        (cores / threads).max(1)
    });
    let mine: Vec<&GeneratedCase> = cases
        .iter()
        .filter(|c| c.index % ranks.size == ranks.rank)
        .collect();
    let root = ranks.rank == 0;
    let quiet = Console {
        quiet: out.quiet || !root,
    };
    quiet.say(format!(
        "sweep {}: {} cases ({} design, {} parameters){}; {} concurrent runs of {} threads{}",
        sweep.title,
        cases.len(),
        sweep.design.name(),
        sweep.parameters.len(),
        if ranks.size > 1 {
            format!(" over {} MPI ranks", ranks.size)
        } else {
            String::new()
        },
        jobs,
        threads,
        if ranks.size > 1 { " per rank" } else { "" }
    ));
    let results = match made {
        Ok(()) => run_cases(&mine, &cases_dir, jobs, threads, args.resume, &quiet),
        Err(e) => mine
            .iter()
            .map(|c| failed(c.index, &format!("failed: {e}")))
            .collect(),
    };
    let mut bytes = Vec::new();
    for r in &results {
        r.encode(&mut bytes);
    }
    let Some(all) = ranks.gather(bytes) else {
        return Ok(());
    };
    let mut results = Vec::new();
    for b in all {
        results.extend(
            CaseResult::decode_all(&b).map_err(|e| {
                CliError::Failed(format!("the results gathered from the ranks: {e}"))
            })?,
        );
    }
    results.sort_by_key(|r| r.index);
    write_results(&sweep, &cases, &results, &out_dir, args.sweep)?;
    let bad: Vec<&GeneratedCase> = cases
        .iter()
        .filter(|c| !results.iter().any(|r| r.index == c.index && r.complete()))
        .collect();
    let kept = results.iter().filter(|r| r.kept).count();
    out.say(format!(
        "wrote {}: results.csv, timing.csv, report.md, plots/ ({} complete{}, {} failed)",
        out_dir.display(),
        cases.len() - bad.len(),
        if kept > 0 {
            format!(", {kept} kept from before")
        } else {
            String::new()
        },
        bad.len()
    ));
    if bad.is_empty() {
        Ok(())
    } else {
        let names: Vec<&str> = bad.iter().map(|c| c.name.as_str()).collect();
        Err(CliError::Failed(format!(
            "{} of {} cases failed ({}); see {}",
            bad.len(),
            cases.len(),
            names.join(", "),
            out_dir.join("results.csv").display()
        )))
    }
}

fn failed(index: usize, status: &str) -> CaseResult {
    CaseResult {
        index,
        status: status.to_string(),
        outputs: [None; blockfrac_sweep::OUTPUTS.len()],
        run_seconds: None,
        wall_seconds: None,
        kept: false,
    }
}

/// The sweep-level files, on rank 0.
fn write_results(
    sweep: &Sweep,
    cases: &[GeneratedCase],
    results: &[CaseResult],
    dir: &Path,
    sweep_file: &Path,
) -> Result<(), CliError> {
    write_text(
        &dir.join("results.csv"),
        &blockfrac_sweep::results_csv(sweep, cases, results),
    )?;
    write_text(
        &dir.join("timing.csv"),
        &blockfrac_sweep::timing_csv(cases, results),
    )?;
    let text = std::fs::read_to_string(sweep_file).unwrap_or_default();
    write_text(&dir.join("sweep.toml"), &text)?;
    blockfrac_sweep::report::write(dir, sweep, cases, results)
        .map_err(|e| CliError::Failed(e.to_string()))
}

/// Run (or keep) the cases, `jobs` at once; a result for every case.
fn run_cases(
    cases: &[&GeneratedCase],
    cases_dir: &Path,
    jobs: usize,
    threads: usize,
    resume: bool,
    out: &Console,
) -> Vec<CaseResult> {
    let exe = std::env::current_exe().unwrap_or_else(|_| PathBuf::from("blockfrac"));
    let bar = if out.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(cases.len() as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:30} {pos}/{len} cases {msg} [{elapsed_precise}, ETA {eta}]",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs.min(cases.len()) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(case) = cases.get(k) else { break };
                let dir = cases_dir.join(&case.name);
                let r = one_case(&exe, case, &dir, threads, resume);
                bar.inc(1);
                bar.set_message(format!("({}: {})", case.name, r.status));
                if let Ok(mut v) = results.lock() {
                    v.push(r);
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut v = results.into_inner().unwrap_or_default();
    v.sort_by_key(|r| r.index);
    v
}

/// Keep, resume or run one case in `dir`.
fn one_case(
    exe: &Path,
    case: &GeneratedCase,
    dir: &Path,
    threads: usize,
    resume: bool,
) -> CaseResult {
    let case_file = dir.join("case.toml");
    wait_for_orphan(dir);
    let same_case = std::fs::read_to_string(&case_file)
        .is_ok_and(|t| blockfrac_sweep::same_case(&t, &case.text));
    if resume && same_case {
        let status = std::fs::read_to_string(dir.join("status.txt")).unwrap_or_default();
        if status.lines().next() == Some(blockfrac_sweep::results::COMPLETE) {
            let mut r = CaseResult::read(case.index, dir, None);
            r.kept = true;
            return r;
        }
        if dir.join("checkpoint.bin").exists() {
            let t0 = Instant::now();
            let resumed = spawn_run(exe, dir, threads, &["run", "--resume", &path(dir)]);
            // Exit 2: the checkpoint was refused; run the case again from the start.
            if resumed != Err(Some(2)) {
                let mut r =
                    CaseResult::read(case.index, dir, resumed.err().map(describe).as_deref());
                r.wall_seconds = Some(t0.elapsed().as_secs_f64());
                return r;
            }
        }
    }
    let t0 = Instant::now();
    // A fresh folder: nothing of an earlier attempt can pass for this run's output.
    let _ = std::fs::remove_dir_all(dir);
    if let Err(e) =
        std::fs::create_dir_all(dir).and_then(|()| std::fs::write(&case_file, &case.text))
    {
        return failed(case.index, &format!("failed: {}: {e}", dir.display()));
    }
    let ran = spawn_run(
        exe,
        dir,
        threads,
        &["run", &path(&case_file), "--out", &path(dir), "--force"],
    );
    let mut r = CaseResult::read(case.index, dir, ran.err().map(describe).as_deref());
    r.wall_seconds = Some(t0.elapsed().as_secs_f64());
    r
}

fn path(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// How a run process ended badly: `Some(code)`, or `None` when killed by a signal
/// (or not started).
type Ended = Result<(), Option<i32>>;

fn describe(e: Option<i32>) -> String {
    match e {
        Some(c) => format!("the run exited with code {c}"),
        None => "the run was killed by a signal or could not start".into(),
    }
}

/// Run `blockfrac --threads K --quiet ARGS` with its output in `dir/log.txt`.
fn spawn_run(exe: &Path, dir: &Path, threads: usize, args: &[&str]) -> Ended {
    let log = std::fs::File::create(dir.join("log.txt"));
    let (stdout, stderr) = match log.and_then(|f| Ok((f.try_clone()?, f))) {
        Ok((a, b)) => (Stdio::from(a), Stdio::from(b)),
        Err(_) => (Stdio::null(), Stdio::null()),
    };
    let mut cmd = Command::new(exe);
    cmd.args(["--threads", &threads.to_string(), "--quiet"])
        .args(args)
        .env(PARENT_ENV, std::process::id().to_string())
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr);
    // The run is a plain process, not a member of the sweep's MPI job.
    for (k, _) in std::env::vars_os() {
        let k = k.to_string_lossy();
        if k.starts_with("OMPI_") || k.starts_with("PMIX_") || k.starts_with("PMI_") {
            cmd.env_remove(k.as_ref());
        }
    }
    let mut child = match cmd.spawn() {
        Ok(c) => c,
        Err(_) => return Err(None),
    };
    let _ = std::fs::write(dir.join("pid"), child.id().to_string());
    let status = child.wait();
    let _ = std::fs::remove_file(dir.join("pid"));
    match status {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(s.code()),
        Err(_) => Err(None),
    }
}

/// A run of an earlier sweep that was killed may still be ending in `dir` (it exits
/// within 0.1 s of its parent's death): wait until it is gone (at most 30 s).
fn wait_for_orphan(dir: &Path) {
    let Ok(pid) = std::fs::read_to_string(dir.join("pid")) else {
        return;
    };
    let proc_dir = Path::new("/proc").join(pid.trim());
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(30) {
        let cmdline = std::fs::read(proc_dir.join("cmdline")).unwrap_or_default();
        if !String::from_utf8_lossy(&cmdline).contains(&*dir.to_string_lossy()) {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}
