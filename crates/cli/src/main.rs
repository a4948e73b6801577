//! The `blockfrac` command line: commands only, no physics.
//!
//! Exit codes: 0 success; 1 the work could not be done (a failed check of results, or a
//! command whose engine is not built yet); 2 bad input (case file, mesh, arguments);
//! 130 and 143 a run stopped by SIGINT or SIGTERM with a checkpoint (128 + the signal).

mod commands;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// blockfrac: 3D distinct-element simulation of hydraulic fracturing from a wellbore.
#[derive(Parser, Debug)]
#[command(name = "blockfrac", version, about, long_about = None)]
struct Cli {
    /// Print only errors and the final result.
    #[arg(long, global = true)]
    quiet: bool,
    /// Number of worker threads (default: all cores).
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the extended leak-off test of a case (default: the embedded reference case).
    /// Ctrl-C (SIGINT) or SIGTERM stops it at the end of its step with a checkpoint to
    /// resume from (exit 130 or 143); a second signal ends it at once.
    Run {
        /// The case file (TOML). Without it, the reference case embedded in the binary.
        case: Option<PathBuf>,
        /// Output run folder (default runs/<case name>).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Write over an existing run folder.
        #[arg(long)]
        force: bool,
        /// Flow only: the schedule through the joint network with apertures fixed at
        /// their in-situ values, no mechanics (writes timeseries.csv).
        #[arg(long)]
        flow_only: bool,
        /// Resume the run in this folder from its last checkpoint (the case is the one
        /// the run was started with, and must not have changed).
        #[arg(long, value_name = "DIR", conflicts_with_all = ["case", "out", "force", "flow_only"])]
        resume: Option<PathBuf>,
        /// Wall-clock time between checkpoints (checkpoint.bin in the run folder, with
        /// timeseries.csv and pressure.png so far), e.g. "30 s", "5 min"; 0 after every
        /// step. Default 60 s.
        #[arg(long, value_name = "TIME")]
        checkpoint_every: Option<String>,
    },
    /// Calibrate the fictitious joints of a case by virtual laboratory tests: block E_b,
    /// nu_b and joint tensile strength such that the assembly reproduces [rock]. Writes
    /// calibration.toml (a case fragment), report.md and the stress-strain curves.
    Calibrate {
        /// The case file (TOML). Without it, the embedded reference case.
        case: Option<PathBuf>,
        /// Output folder (default runs/<case name>-calibration).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Write over an existing folder.
        #[arg(long)]
        force: bool,
    },
    /// Validate a case file (types, units, ranges, files) and make every check `mesh` and
    /// `run` make on it before their work (the mesh's estimated block count within the
    /// generator's limit, a Gmsh file read, what `run` refuses), without meshing or
    /// running it.
    Check {
        /// The case file (TOML).
        case: PathBuf,
    },
    /// Run the verification cases against analytical solutions (exit 1 if any fails).
    Verify {
        /// The full sizes (the reference model) instead of the smoke sizes.
        #[arg(long)]
        full: bool,
        /// Write the cases' plots (PNG; full size: the propagation's) into this folder.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
    },
    /// Time the reference model (release mode): the first solve (medians of repeats)
    /// and the fracturing steps after breakdown.
    Bench {
        /// Repetitions of the first solve, in-situ and excavation (0: skip it).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Also run the explicit dynamic-relaxation solver, capped at N steps (0: skip).
        #[arg(long, value_name = "N", default_value_t = 0)]
        explicit_steps: usize,
        /// Steps timed from breakdown in the fracturing part (0: skip it).
        #[arg(long, value_name = "N", default_value_t = 10)]
        fracturing_steps: usize,
        /// The case file of both parts (default: the embedded reference case). A case
        /// meshed finer shows how the cost grows.
        #[arg(long, value_name = "CASE")]
        case: Option<PathBuf>,
    },
    /// Build the block model of a case and write it for ParaView.
    Mesh {
        /// The case file (TOML). Without it, the embedded reference case.
        case: Option<PathBuf>,
        /// Output folder (created if missing): blocks.vtu, joints.vtu, boundary.vtu.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Also write the mesh as Gmsh MSH 4.1 (mesh.msh).
        #[arg(long)]
        msh: bool,
    },
    /// Run a sensitivity study: the cases of a sweep file (a base case and parameters by
    /// key path), one run folder each, then results.csv, report.md and plots.
    Sweep {
        /// The sweep file (TOML).
        sweep: PathBuf,
        /// The sweep's folder (one run folder per case under cases/).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Concurrent runs (default: the cores divided by --threads-per-run; 1 per MPI rank).
        #[arg(long, value_name = "N")]
        jobs: Option<usize>,
        /// Threads of each run (default 1).
        #[arg(long, value_name = "K")]
        threads_per_run: Option<usize>,
        /// Keep the finished cases of the sweep in --out and run the rest.
        #[arg(long)]
        resume: bool,
    },
    /// Interpret a measured pressure record (CSV of time, pressure, rate): LOP, FBP, FPP,
    /// ISIP, closure (square-root-of-time, G-function), reopening, stress estimates.
    Xlot {
        /// The record: CSV with columns time, pressure and rate (or injectionRate), units
        /// in the header as `pressure [psi]` or given below.
        record: PathBuf,
        /// Unit of the time column when the header has none (default s).
        #[arg(long, value_name = "U")]
        time_unit: Option<String>,
        /// Unit of the pressure column when the header has none (psi, MPa, kPa, bar, Pa).
        #[arg(long, value_name = "U")]
        pressure_unit: Option<String>,
        /// Unit of the rate column when the header has none (cc/s, L/min, m3/s, bbl/min...).
        #[arg(long, value_name = "U")]
        rate_unit: Option<String>,
        /// Pore pressure at the gauge, absolute, for the sigma_H estimate (16.3MPa; a bare
        /// number is in the record's pressure unit).
        #[arg(long, value_name = "P")]
        pore_pressure: Option<String>,
        /// Write picks.json (SI units) into this folder (created if missing).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(pid) = std::env::var_os(commands::sweep::PARENT_ENV) {
        commands::sweep::exit_with_parent(&pid);
    }
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("error: --threads must be at least 1");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: cannot start {n} threads: {e}");
            return ExitCode::from(1);
        }
    }
    let out = commands::Console { quiet: cli.quiet };
    let result = match cli.command {
        Command::Run {
            case,
            out: dir,
            force,
            flow_only: true,
            ..
        } => commands::flow::run(case.as_deref(), dir.as_deref(), force, &out),
        Command::Run {
            case,
            out: dir,
            force,
            flow_only: false,
            resume,
            checkpoint_every,
        } => commands::run::run(
            &commands::run::RunArgs {
                case: case.as_deref(),
                out_dir: dir.as_deref(),
                force,
                resume: resume.as_deref(),
                checkpoint_every: checkpoint_every.as_deref(),
            },
            &out,
        ),
        Command::Check { case } => commands::check::run(&case, &out),
        Command::Calibrate {
            case,
            out: dir,
            force,
        } => commands::calibrate::run(case.as_deref(), dir.as_deref(), force, &out),
        Command::Verify { full, plots } => commands::verify::run(full, plots.as_deref(), &out),
        Command::Bench {
            repeat,
            explicit_steps,
            fracturing_steps,
            case,
        } => commands::bench::run(
            &commands::bench::BenchArgs {
                repeat,
                explicit_steps,
                fracturing_steps,
                case: case.as_deref(),
            },
            &out,
        ),
        Command::Mesh {
            case,
            out: dir,
            msh,
        } => commands::mesh::run(case.as_deref(), &dir, msh, &out),
        Command::Sweep {
            sweep,
            out: dir,
            jobs,
            threads_per_run,
            resume,
        } => commands::sweep::run(
            &commands::sweep::SweepArgs {
                sweep: &sweep,
                out: &dir,
                jobs,
                threads_per_run,
                resume,
            },
            &out,
        ),
        Command::Xlot {
            record,
            time_unit,
            pressure_unit,
            rate_unit,
            pore_pressure,
            out: dir,
        } => commands::xlot::run(
            &commands::xlot::XlotArgs {
                record,
                units: blockfrac_xlot::CsvUnits {
                    time: time_unit,
                    pressure: pressure_unit,
                    rate: rate_unit,
                },
                pore_pressure,
                out: dir,
            },
            &out,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(e.code())
        }
    }
}
