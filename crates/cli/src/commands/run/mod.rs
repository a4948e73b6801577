//! `blockfrac run [CASE] [--out DIR]`: the XLOT, blockfrac's main job.
//!
//! Stages: (1) in-situ stress in equilibrium; (2) the excavated borehole equilibrated
//! with the wall at the initial well pressure (joints may break there); (3) the injection
//! schedule, coupled (`blockfrac_sim::coupling`). The run folder gets, as the run goes:
//! `status.txt` (`incomplete` until the end), the ParaView series `blocks.pvd` /
//! `joints.pvd` with a VTU pair at t = 0 and at the case's output times; at every
//! checkpoint `checkpoint.bin` and the time series and pressure plot so far
//! (`timeseries.csv`, `pressure.png`: `observer`); at the end `timeseries.csv`,
//! `summary.json`, `report.md`, `pressure.png` with the picks and `fracture.png` (the
//! fracture seen normal to its plane: `fracture_map`; also when the run fails or is
//! interrupted). A run that fails keeps what it computed: the time series up to the last
//! accepted step, the VTU written so far, and `status.txt` saying why it stopped. SIGINT or SIGTERM stops the run at the
//! end of its step with a checkpoint to resume from (`interrupt`).
//!
//! The stages are run by the simulator's driver (`blockfrac_sim::driver`); this module
//! sets the run up from the case, and writes what the run gives as it goes
//! (`observer`, `record`, `series`).
//!
//! Time step: adaptive, first step 0.05 s, between 1e-4 s and 10 s, aiming at
//! `[solver] pressure_step` (default 0.25 MPa) of well-pressure change per step (halved
//! after a step that needed cuts). Not by the joints broken per step: at breakdown under
//! rate control the growth is mechanically unstable, and a shorter step does not break
//! fewer joints.

mod fracture_map;
mod interrupt;
mod observer;
mod record;
mod series;

use std::path::{Path, PathBuf};
use std::time::Instant;

use blockfrac_case::Case;
use blockfrac_sim::coupling::{Coupled, Settings};
use blockfrac_sim::driver::{self, AdaptiveStep, Driver, Stepping, WellboreSetUp};
use blockfrac_sim::flow::FlowNetwork;
use blockfrac_sim::joint::JointParams;
use blockfrac_sim::mech::fracture::FailureSettings;
use blockfrac_sim::model::BlockModel;

use super::{
    build_model, calibrate, checkpoint, load_case, mech_input, run_folder, write_text, CliError,
    Console,
};
use observer::RunObserver;
use record::{csv, rows_view, RunState};

/// The adaptive step of `blockfrac run` (module docs).
pub(crate) fn stepping(case: &Case) -> Stepping {
    Stepping::Adaptive(AdaptiveStep {
        first: 0.05,
        min: 1e-4,
        max: 10.0,
        pressure_change: case.solver.pressure_step,
    })
}

/// What `blockfrac run` is asked to do.
pub struct RunArgs<'a> {
    /// The case file (`None`: the embedded reference case).
    pub case: Option<&'a Path>,
    /// The run folder (`None`: `runs/<case name>`).
    pub out_dir: Option<&'a Path>,
    /// Write over an existing run folder.
    pub force: bool,
    /// Resume the run in this folder from its checkpoint (`case` and `out_dir` unset).
    pub resume: Option<&'a Path>,
    /// Wall-clock time between checkpoints ("5 min"; 0: every step).
    pub checkpoint_every: Option<&'a str>,
}

/// Why `run` refuses a case with a fracture energy. The mechanics solves the softening
/// law (`blockfrac_sim::mech::fracture`, "Softening"), verified by the radial fracture's
/// toughness vertex on blocks of a few centimetres; a cohesive zone needs several blocks
/// across it (`E' G_f / T^2` of at least about five block sizes), which the XLOT models'
/// 0.2 m blocks do not give at rock-like G_f and T, and the law is not tested with the
/// well, its casing and the fictitious joints.
pub const SOFTENING_NOT_IN_RUN: &str = "the softening law is not taken by `run` yet: a cohesive zone needs several blocks across it (E' G_f / T^2 of about five block sizes or more), which the XLOT models' 0.2 m blocks do not give, and it is verified only by the radial fracture's toughness vertex (`blockfrac verify`); leave fracture_energy out (brittle failure)";

/// The checks `run` makes on a case before any work besides its mesh's
/// ([`super::mesh_estimate`]), which `check` makes too: no fracture energy
/// ([`SOFTENING_NOT_IN_RUN`]), and without calibration a joint stiffness given
/// ([`calibrate::given_stiffness`]).
pub fn inputs(c: &Case) -> Result<(), CliError> {
    if c.joints.fracture_energy.is_some() {
        return Err(CliError::Input(format!(
            "[joints] fracture_energy: {SOFTENING_NOT_IN_RUN}"
        )));
    }
    if !c.joints.calibrate {
        calibrate::given_stiffness(c)?;
    }
    Ok(())
}

/// Run the XLOT of a case, or resume one from its checkpoint.
pub fn run(args: &RunArgs, out: &Console) -> Result<(), CliError> {
    let every = checkpoint::interval(args.checkpoint_every)?;
    let loaded = args.resume.map(checkpoint::load).transpose()?;
    let case_path: Option<PathBuf> = match &loaded {
        Some(l) => l.case.path.clone(),
        None => args.case.map(Path::to_path_buf),
    };
    let case = case_path.as_deref();
    let c = load_case(case)?;
    inputs(&c)?;
    super::mesh_estimate(&c)?;
    let case_id = match &loaded {
        Some(l) => l.case.clone(),
        None => checkpoint::CaseId::of(case)?,
    };
    let dir = match args.resume {
        Some(d) => {
            let status = std::fs::read_to_string(d.join("status.txt")).unwrap_or_default();
            if status.starts_with("complete") {
                return Err(CliError::Input(format!(
                    "{}: the run is complete; there is nothing to resume",
                    d.display()
                )));
            }
            d.to_path_buf()
        }
        None => run_folder(case, args.out_dir, args.force)?,
    };
    write_text(&dir.join("status.txt"), "incomplete: running\n")?;
    let result = execute(&c, case, &case_id, loaded.as_ref(), &dir, every, out);
    if let Err(e) = &result {
        // Whatever stopped the run (a failed step, a full disk), the folder says why;
        // what it had written stays (every file is replaced atomically).
        let msg = e.to_string();
        let why = msg.strip_prefix("error: ").unwrap_or(&msg);
        let _ = write_text(&dir.join("status.txt"), &format!("incomplete: {why}\n"));
    }
    result
}

/// The run after its folder is set up: stages 1 and 2, then the schedule from its start
/// or from `loaded`'s checkpoint.
fn execute(
    c: &Case,
    case: Option<&Path>,
    case_id: &checkpoint::CaseId,
    loaded: Option<&checkpoint::Loaded>,
    dir: &Path,
    every: f64,
    out: &Console,
) -> Result<(), CliError> {
    let t_run = Instant::now();
    let name = case.map_or("the embedded reference case".to_string(), |p| {
        p.display().to_string()
    });
    out.say(format!("case: {name} ({})", c.title));
    out.say(format!("worker threads: {}", rayon::current_num_threads()));
    out.say(super::growth_line(c));
    let (props, m) = properties_and_model(c, out)?;
    let model = &m.blocks;
    let (mut cp, set_up) = coupled_model(c, model, &props, out)?;
    let mut timing: Vec<(String, f64)> = vec![
        ("mesh".into(), m.mesh_seconds),
        ("block model".into(), m.model_seconds),
        ("stage 1, in-situ".into(), set_up.seconds[0]),
        ("stage 2, excavation".into(), set_up.seconds[1]),
    ];

    // Stage 3: the schedule, coupled.
    let t0 = Instant::now();
    let on_boundary = cp.flow.network().joints_on_boundary(model.joints.len());
    let stages = super::stages(c);
    let driver = Driver {
        stepping: stepping(c),
        checkpoint_every: every,
    };
    let (started, quiet) = ((t_run, t0), out.quiet);
    let p_w0 = c.wellbore.initial_pressure;
    let mut obs = RunObserver::new(c, model, on_boundary, dir, case_id, quiet, started);
    interrupt::install()?;
    match loaded {
        Some(l) => obs.state = resume(l, dir, &mut cp, stages.len(), out)?,
        None => obs.start(&cp, driver.start(&stages, cp.flow.time()), p_w0)?,
    }
    let outcome = obs.run(&driver, &mut cp, &stages);
    // The fracture as it stands, however the schedule ended (also when interrupted).
    obs.write_fracture_map(&cp)?;
    let outcome = outcome?;
    let failure_msg = outcome.err().map(|f| {
        format!(
            "stage {} ({}) at t = {:.3} s: {}",
            f.stage + 1,
            obs.stage_name(f.stage),
            f.time,
            f.error
        )
    });
    let st = obs.state;
    timing.push((
        "stage 3, schedule".into(),
        st.seconds_before.1 + t0.elapsed().as_secs_f64(),
    ));
    let seconds = st.seconds_before.0 + t_run.elapsed().as_secs_f64();
    finish(dir, c, &st, &timing, seconds, failure_msg, out)
}

/// Stages 1 and 2 of case `c` on `model` (its calibrated `props`), each announced, and
/// the coupled model ready for the schedule: what `run` and `bench` start stage 3 from.
pub(crate) fn coupled_model<'a>(
    c: &Case,
    model: &'a BlockModel,
    props: &calibrate::Properties,
    out: &Console,
) -> Result<(Coupled<'a>, WellboreSetUp), CliError> {
    // `run` writes the reason into status.txt.
    let failed = |e: &dyn std::fmt::Display| CliError::Failed(e.to_string());
    let input = mech_input(c, props);
    let params: Vec<JointParams> = (0..model.joints.len())
        .map(|k| {
            let (kn, ks) = input.joints.of(model, k);
            super::joint_law(c, kn, ks, props.tensile_strength)
        })
        .collect();
    let p_w0 = c.wellbore.initial_pressure;
    let failure = FailureSettings::coupled();
    let (mech, set_up) =
        driver::wellbore(model, &input, params, p_w0, &failure).map_err(|e| failed(&e))?;
    out.say(format!(
        "stage 1, in-situ stress: {} CG iterations, ratio {:.1e}",
        set_up.in_situ.iterations, set_up.in_situ.ratio
    ));
    let exc = set_up.excavation;
    out.say(format!(
        "stage 2, excavation (wall at {:.2} MPa): {} solves, {} CG iterations, {} joints broken",
        p_w0 / 1e6,
        exc.passes,
        exc.cg_iterations,
        exc.broken_tension + exc.broken_shear
    ));
    let net = FlowNetwork::from_model(model).map_err(|e| failed(&e))?;
    let settings = Settings {
        failure,
        ..Settings::default()
    };
    let mut cp = Coupled::new(
        model,
        mech,
        net,
        super::flow_params(c),
        c.joints.crack_flow,
        settings,
    )
    .map_err(|e| failed(&e))?;
    // No knot below water's cavitation pressure (ARCHITECTURE.md, "Flow").
    cp.flow
        .set_cavitation(Some(blockfrac_sim::flow::WATER_CAVITATION_PRESSURE));
    Ok((cp, set_up))
}

/// Write the run's time series, summary and report; `failure`: why the run stopped
/// early (the folder's status then stays incomplete); `seconds`: the run's wall-clock
/// time.
fn finish(
    dir: &Path,
    c: &Case,
    st: &RunState,
    timing: &[(String, f64)],
    seconds: f64,
    failure: Option<String>,
    out: &Console,
) -> Result<(), CliError> {
    write_text(&dir.join("timeseries.csv"), &csv(&st.rows))?;
    let max_balance = st.rows.iter().map(|r| r.balance_error).fold(0.0, f64::max);
    let report = super::xlot_report::write(
        dir,
        c,
        &rows_view(&st.rows),
        timing,
        max_balance,
        seconds,
        failure.as_deref(),
    )?;
    out.say(report);
    if let Some(msg) = failure {
        return Err(CliError::Failed(msg));
    }
    write_text(&dir.join("status.txt"), "complete\n")?;
    // A complete run has nothing to resume.
    let _ = std::fs::remove_file(dir.join(checkpoint::FILE));
    out.say(format!(
        "wrote {}: timeseries.csv, summary.json, report.md, pressure.png, fracture.png, blocks.pvd, joints.pvd ({} output times)",
        dir.display(),
        st.vtu_times.len()
    ));
    Ok(())
}

/// The calibrated properties of case `c` and its block model, each announced.
pub(crate) fn properties_and_model(
    c: &Case,
    out: &Console,
) -> Result<(calibrate::Properties, super::Model), CliError> {
    let props = calibrate::properties(c, out)?;
    out.say(format!(
        "blocks E_b {:.3} GPa, nu_b {:.4}; joint T {:.3} MPa ({})",
        props.elastic.youngs_modulus / 1e9,
        props.elastic.poisson_ratio,
        props.tensile_strength / 1e6,
        props.source
    ));
    let m = build_model(c)?;
    let model = &m.blocks;
    out.say(format!(
        "block model: {} blocks, {} joints, {} knots ({:.2} s mesh, {:.2} s model)",
        model.blocks.len(),
        model.joints.len(),
        model.knots.len(),
        m.mesh_seconds,
        m.model_seconds
    ));
    Ok((props, m))
}

/// The run state of a checkpoint, with the coupled model `cp` put back as it was.
fn resume(
    l: &checkpoint::Loaded,
    dir: &Path,
    cp: &mut Coupled,
    stages: usize,
    out: &Console,
) -> Result<RunState, CliError> {
    let path = dir.join(checkpoint::FILE);
    let mut r = l.body();
    let st = RunState::decode(&mut r).map_err(|e| checkpoint::bad(&path, e))?;
    cp.resume(&mut r).map_err(|e| checkpoint::bad(&path, e))?;
    r.finish().map_err(|e| checkpoint::bad(&path, e))?;
    if st.progress.stage > stages || st.rows.is_empty() {
        return Err(checkpoint::bad(
            &path,
            "the run state does not fit the case",
        ));
    }
    out.say(format!(
        "resumed at t = {:.3} s (stage {}, {} steps done)",
        cp.flow.time(),
        st.progress.stage + 1,
        st.rows.len() - 1
    ));
    Ok(st)
}
