//! `blockfrac run [CASE] [--out DIR]`: the XLOT, blockfrac's main job.
//!
//! Stages: (1) in-situ stress in equilibrium; (2) the excavated borehole equilibrated
//! with the wall at the initial well pressure (joints may break there); (3) the injection
//! schedule, coupled (`blockfrac_sim::coupling`). The run folder gets, as the run goes:
//! `status.txt` (`incomplete` until the end), the ParaView series `blocks.pvd` /
//! `joints.pvd` with a VTU pair at t = 0 and at the case's output times; at the end
//! `timeseries.csv`, `summary.json`, `report.md` and `pressure.png`. A run that fails
//! keeps what it computed: the time series up to the last accepted step, the VTU written
//! so far, and `status.txt` saying why it stopped.
//!
//! Time step: adaptive, first step 0.05 s, between 1e-4 s and 10 s, aiming at 0.25 MPa
//! of well-pressure change per step (halved after a step that needed cuts). Not by the
//! joints broken per step: at breakdown under rate control the growth is mechanically
//! unstable, and a shorter step does not break fewer joints (measured: steps shrinking
//! to 1e-4 s each broke hundreds).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use blockfrac_case::Case;
use blockfrac_report::{write_pvd, write_vtu, Cells, Field, FieldValues};
use blockfrac_sim::coupling::{fracture_geometry, Coupled, FractureGeometry, Settings};
use blockfrac_sim::flow::FlowNetwork;
use blockfrac_sim::joint::JointParams;
use blockfrac_sim::mech::fracture::FailureSettings;
use blockfrac_sim::mech::Mechanics;
use blockfrac_sim::output::stage_fields;
use blockfrac_sim::BlockModel;

use super::{
    build_model, calibrate, checkpoint, load_case, mech_input, write_text, CliError, Output,
};
use blockfrac_sim::checkpoint::{CheckpointError, Reader, Writer};

/// The first step of every stage, s.
const FIRST_STEP: f64 = 0.05;

/// The run folder: `out_dir`, or `runs/<case file stem>` (`runs/paper_xlot` for the
/// embedded case). An existing one is an input error unless `force`.
pub fn run_folder(
    case: Option<&Path>,
    out_dir: Option<&Path>,
    force: bool,
) -> Result<PathBuf, CliError> {
    run_folder_named(case, out_dir, force, "")
}

/// [`run_folder`] with `suffix` after the case name in the default folder
/// (`runs/<case name><suffix>`).
pub fn run_folder_named(
    case: Option<&Path>,
    out_dir: Option<&Path>,
    force: bool,
    suffix: &str,
) -> Result<PathBuf, CliError> {
    let stem = case
        .and_then(|p| p.file_stem())
        .map_or("paper_xlot".to_string(), |s| {
            s.to_string_lossy().into_owned()
        });
    let dir: PathBuf = out_dir.map_or_else(
        || Path::new("runs").join(format!("{stem}{suffix}")),
        Path::to_path_buf,
    );
    if dir.exists() && !force {
        return Err(CliError::Input(format!(
            "{} exists: choose another --out or pass --force to write over it",
            dir.display()
        )));
    }
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
    Ok(dir)
}

/// One row of the time series.
#[derive(Clone, Copy, Debug)]
struct Row {
    time: f64,
    stage: usize,
    well_pressure: f64,
    rate: f64,
    injected: f64,
    balance_error: f64,
    dt: f64,
    iterations: usize,
    cg: usize,
    frac: FractureGeometry,
}

const HEADER: &str = "time_s,stage,well_pressure_Pa,rate_m3_per_s,injected_m3,fracture_joints,\
fracture_area_m2,fracture_volume_m3,max_aperture_m,max_distance_m,angle_to_sigma_h_deg,\
extent_x_m,extent_y_m,extent_z_m,failed_tension,failed_shear,reached_boundary,\
balance_error,dt_s,iterations,cg_iterations";

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(HEADER);
    s.push('\n');
    for r in rows {
        let f = &r.frac;
        let _ = writeln!(
            s,
            "{:?},{},{:?},{:?},{:?},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{},{},{},{:?},{:?},{},{}",
            r.time,
            r.stage + 1,
            r.well_pressure,
            r.rate,
            r.injected,
            f.joints,
            f.area,
            f.volume,
            f.max_aperture,
            f.max_distance,
            f.angle_to_sigma_h,
            f.extent[0],
            f.extent[1],
            f.extent[2],
            f.failed.0,
            f.failed.1,
            u8::from(f.reached_boundary),
            r.balance_error,
            r.dt,
            r.iterations,
            r.cg
        );
    }
    s
}

impl Row {
    fn encode(&self, w: &mut Writer) {
        for x in [self.time, self.well_pressure, self.rate, self.injected] {
            w.f64(x);
        }
        w.f64(self.balance_error);
        w.f64(self.dt);
        for n in [self.stage, self.iterations, self.cg] {
            w.usize(n);
        }
        let f = &self.frac;
        w.usize(f.joints);
        for x in [
            f.area,
            f.volume,
            f.angle_to_sigma_h,
            f.max_distance,
            f.max_aperture,
        ] {
            w.f64(x);
        }
        for x in f.normal.iter().chain(&f.extent) {
            w.f64(*x);
        }
        w.usize(f.failed.0);
        w.usize(f.failed.1);
        w.bool(f.reached_boundary);
    }

    fn decode(r: &mut Reader) -> Result<Row, CheckpointError> {
        const W: &str = "time series";
        let time = r.f64(W)?;
        let well_pressure = r.f64(W)?;
        let rate = r.f64(W)?;
        let injected = r.f64(W)?;
        let balance_error = r.f64(W)?;
        let dt = r.f64(W)?;
        let stage = r.usize(W)?;
        let iterations = r.usize(W)?;
        let cg = r.usize(W)?;
        let joints = r.usize(W)?;
        let area = r.f64(W)?;
        let volume = r.f64(W)?;
        let angle_to_sigma_h = r.f64(W)?;
        let max_distance = r.f64(W)?;
        let max_aperture = r.f64(W)?;
        let normal = [r.f64(W)?, r.f64(W)?, r.f64(W)?];
        let extent = [r.f64(W)?, r.f64(W)?, r.f64(W)?];
        let failed = (r.usize(W)?, r.usize(W)?);
        let reached_boundary = r.bool(W)?;
        Ok(Row {
            time,
            stage,
            well_pressure,
            rate,
            injected,
            balance_error,
            dt,
            iterations,
            cg,
            frac: FractureGeometry {
                joints,
                area,
                volume,
                normal,
                angle_to_sigma_h,
                extent,
                max_distance,
                max_aperture,
                failed,
                reached_boundary,
            },
        })
    }
}

/// What the schedule loop carries from step to step besides the coupled model: all a
/// checkpoint needs to go on as the uninterrupted run would.
struct RunState {
    /// The stage under way (index into the schedule).
    stage: usize,
    /// Its end, s from the start of the schedule.
    stage_end: f64,
    /// The next step's length, s.
    dt: f64,
    /// The next output time's index.
    next_output: usize,
    /// The times of the VTU pairs written, s.
    vtu_times: Vec<f64>,
    /// The time series so far.
    rows: Vec<Row>,
    /// Wall-clock time of the whole run and of the schedule before this session, s.
    seconds_before: (f64, f64),
}

impl RunState {
    /// Encode the state, with `seconds` (s, whole run and schedule) of this session
    /// added to the wall-clock times before it.
    fn encode(&self, w: &mut Writer, seconds: (f64, f64)) {
        w.usize(self.stage);
        w.f64(self.stage_end);
        w.f64(self.dt);
        w.usize(self.next_output);
        w.f64s(&self.vtu_times);
        w.usize(self.rows.len());
        for r in &self.rows {
            r.encode(w);
        }
        w.f64(self.seconds_before.0 + seconds.0);
        w.f64(self.seconds_before.1 + seconds.1);
    }

    fn decode(r: &mut Reader) -> Result<RunState, CheckpointError> {
        let stage = r.usize("stage")?;
        let stage_end = r.f64("stage end")?;
        let dt = r.f64("time step")?;
        let next_output = r.usize("next output")?;
        let vtu_times = r.f64s("output times")?;
        let n = r.usize("time series")?;
        let rows = (0..n)
            .map(|_| Row::decode(r))
            .collect::<Result<Vec<_>, _>>()?;
        let seconds_before = (r.f64("run time")?, r.f64("run time")?);
        Ok(RunState {
            stage,
            stage_end,
            dt,
            next_output,
            vtu_times,
            rows,
            seconds_before,
        })
    }
}

/// Writes the ParaView series as the run goes.
struct Series<'a> {
    dir: &'a Path,
    model: &'a BlockModel,
}

impl Series<'_> {
    /// The VTU pair of the coupled model's state at `time` (s), and the PVD files of
    /// `times` (the times written so far, to which `time` is added).
    fn write(&self, time: f64, cp: &Coupled, times: &mut Vec<f64>) -> Result<(), CliError> {
        let failed = |e: blockfrac_report::ReportError| CliError::Failed(e.to_string());
        let model = self.model;
        let k = times.len();
        let mech = &cp.mech;
        let params = |j: usize| cp.params()[j].clone();
        let f = stage_fields(model, mech, &params, mech.joint_states());
        let cells: Vec<[u32; 4]> = model.blocks.iter().map(|b| b.nodes.map(|n| n.0)).collect();
        write_vtu(
            &self.dir.join(format!("blocks_{k:04}.vtu")),
            &model.node_positions,
            Cells::Tets(&cells),
            &[Field::new(
                "displacement",
                FieldValues::Vector(&f.displacement),
            )],
            &[
                Field::new("stress", FieldValues::Tensor(&f.stress)),
                Field::new("principal_stress", FieldValues::Vector(&f.principal)),
            ],
        )
        .map_err(failed)?;
        let tris: Vec<[u32; 3]> = model
            .joints
            .iter()
            .map(|j| j.contacts.map(|c| c.knot.0))
            .collect();
        write_vtu(
            &self.dir.join(format!("joints_{k:04}.vtu")),
            &model.knots,
            Cells::Triangles(&tris),
            &[],
            &[
                Field::new("normal_stress", FieldValues::Scalar(&f.joint_normal_stress)),
                Field::new("shear_stress", FieldValues::Scalar(&f.joint_shear_stress)),
                Field::new("opening", FieldValues::Scalar(&f.joint_opening)),
                Field::new("aperture", FieldValues::Scalar(&f.joint_aperture)),
                Field::new("fluid_pressure", FieldValues::Scalar(&mech.joint_pressure)),
                Field::new("state", FieldValues::Int(&f.joint_state)),
            ],
        )
        .map_err(failed)?;
        times.push(time);
        for name in ["blocks", "joints"] {
            let files: Vec<(f64, String)> = times
                .iter()
                .enumerate()
                .map(|(i, t)| (*t, format!("{name}_{i:04}.vtu")))
                .collect();
            let refs: Vec<(f64, &str)> = files.iter().map(|(t, f)| (*t, f.as_str())).collect();
            write_pvd(&self.dir.join(format!("{name}.pvd")), &refs).map_err(failed)?;
        }
        Ok(())
    }
}

/// The output times of a case, s from the start of the schedule.
fn output_times(case: &Case) -> Vec<f64> {
    let mut t = case.output.vtu_times.clone();
    if let Some(dt) = case.output.vtu_interval {
        let end = case.total_duration();
        let mut x = dt;
        while x <= end + 1e-9 {
            t.push(x);
            x += dt;
        }
    }
    t.sort_by(f64::total_cmp);
    t.dedup();
    t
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

/// Run the XLOT of a case, or resume one from its checkpoint.
pub fn run(args: &RunArgs, out: &Output) -> Result<(), CliError> {
    let every = checkpoint::interval(args.checkpoint_every)?;
    let loaded = args.resume.map(checkpoint::load).transpose()?;
    let case_path: Option<PathBuf> = match &loaded {
        Some(l) => l.case.path.clone(),
        None => args.case.map(Path::to_path_buf),
    };
    let case = case_path.as_deref();
    let c = load_case(case)?;
    if c.joints.fracture_energy.is_some() {
        return Err(CliError::Input(format!(
            "[joints] fracture_energy: {SOFTENING_NOT_IN_RUN}"
        )));
    }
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
    out: &Output,
) -> Result<(), CliError> {
    let t_run = Instant::now();
    let name = case.map_or("the embedded reference case".to_string(), |p| {
        p.display().to_string()
    });
    out.say(format!("case: {name} ({})", c.title));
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
    let mut timing: Vec<(String, f64)> = vec![
        ("mesh".into(), m.mesh_seconds),
        ("block model".into(), m.model_seconds),
    ];
    // `run` writes the reason into status.txt.
    let failed = |e: &dyn std::fmt::Display| CliError::Failed(e.to_string());
    let input = mech_input(c, &props);
    let params: Vec<JointParams> = (0..model.joints.len())
        .map(|k| {
            let (kn, ks) = input.joints.of(model, k);
            super::joint_law(c, kn, ks, props.tensile_strength)
        })
        .collect();
    let t0 = Instant::now();
    let mut mech =
        Mechanics::new(model, &input, &vec![false; model.joints.len()]).map_err(|e| failed(&e))?;
    let insitu = mech.solve(model).map_err(|e| failed(&e))?;
    timing.push(("stage 1, in-situ".into(), t0.elapsed().as_secs_f64()));
    out.say(format!(
        "stage 1, in-situ stress: {} CG iterations, ratio {:.1e}",
        insitu.iterations, insitu.ratio
    ));
    let t0 = Instant::now();
    mech.set_joint_params(model, params)
        .map_err(|e| failed(&e))?;
    let p_w0 = c.wellbore.initial_pressure;
    mech.excavate(model, p_w0).map_err(|e| failed(&e))?;
    let failure = FailureSettings::coupled();
    let exc = mech
        .solve_with_failure(model, &failure)
        .map_err(|e| failed(&e))?;
    mech.cement_casing(model).map_err(|e| failed(&e))?;
    timing.push(("stage 2, excavation".into(), t0.elapsed().as_secs_f64()));
    out.say(format!(
        "stage 2, excavation (wall at {:.2} MPa): {} solves, {} CG iterations, {} joints broken",
        p_w0 / 1e6,
        exc.passes,
        exc.cg_iterations,
        exc.broken_tension + exc.broken_shear
    ));

    // Stage 3: the schedule, coupled.
    let t0 = Instant::now();
    let net = FlowNetwork::from_model(model).map_err(|e| failed(&e))?;
    let on_boundary = net.joints_on_boundary(model.joints.len());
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
    let sh_dir = super::xlot_report::horizontal_stresses(c).2;
    let axis = c.borehole().axis;
    let geometry = |cp: &Coupled| {
        let a = cp.joint_apertures();
        fracture_geometry(
            model,
            cp.mech.joint_states(),
            &a,
            |j| cp.params()[j].a0,
            sh_dir,
            axis,
            &on_boundary,
        )
    };
    let series = Series { dir, model };
    let stages = super::stages(c);
    let mut st = match &loaded {
        Some(l) => {
            let path = dir.join(checkpoint::FILE);
            let mut r = l.body();
            let st = RunState::decode(&mut r).map_err(|e| checkpoint::bad(&path, e))?;
            cp.resume(&mut r).map_err(|e| checkpoint::bad(&path, e))?;
            r.finish().map_err(|e| checkpoint::bad(&path, e))?;
            if st.stage > stages.len() || st.rows.is_empty() {
                return Err(checkpoint::bad(
                    &path,
                    "the run state does not fit the case",
                ));
            }
            out.say(format!(
                "resumed at t = {:.3} s (stage {}, {} steps done)",
                cp.flow.time(),
                st.stage + 1,
                st.rows.len() - 1
            ));
            st
        }
        None => {
            let mut st = RunState {
                stage: 0,
                stage_end: cp.flow.time() + stages.first().map_or(0.0, |s| s.duration()),
                dt: FIRST_STEP,
                next_output: 0,
                vtu_times: Vec::new(),
                rows: vec![Row {
                    time: 0.0,
                    stage: 0,
                    well_pressure: p_w0,
                    rate: 0.0,
                    injected: 0.0,
                    balance_error: 0.0,
                    dt: 0.0,
                    iterations: 0,
                    cg: 0,
                    frac: geometry(&cp),
                }],
                seconds_before: (0.0, 0.0),
            };
            series.write(0.0, &cp, &mut st.vtu_times)?;
            st
        }
    };
    let outputs = output_times(c);
    let total = c.total_duration();
    let bar = if out.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(1000)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {msg} [{elapsed_precise}, ETA {eta}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    // BLOCKFRAC_TRACE=1 prints one line per accepted step to stderr.
    let trace = std::env::var_os("BLOCKFRAC_TRACE").is_some();
    let mut prof = blockfrac_sim::profile::seconds();
    let (dt_min, dt_max, dp_target) = (1e-4, 10.0, c.solver.pressure_step);
    let mut failure_msg: Option<String> = None;
    let mut last_checkpoint = Instant::now();
    'stages: while st.stage < stages.len() {
        let si = st.stage;
        let stage = &stages[si];
        let sname = c.schedule[si]
            .name
            .clone()
            .unwrap_or_else(|| format!("stage {}", si + 1));
        loop {
            let end = st.stage_end;
            let left = end - cp.flow.time();
            if left <= 1e-9 * end.abs().max(1.0) {
                break;
            }
            let h = landing_step(left, st.dt);
            let w0 = cp.flow.well_pressure();
            let s = match cp.step(h, stage.control()) {
                Ok(s) => s,
                Err(e) => {
                    failure_msg = Some(format!(
                        "stage {} ({sname}) at t = {:.3} s: {e}",
                        si + 1,
                        cp.flow.time()
                    ));
                    break 'stages;
                }
            };
            let frac = geometry(&cp);
            if trace {
                let now = blockfrac_sim::profile::seconds();
                let parts: Vec<String> = (0..now.len())
                    .map(|i| {
                        format!(
                            "{} {:.1}",
                            blockfrac_sim::profile::NAMES[i],
                            now[i] - prof[i]
                        )
                    })
                    .collect();
                prof = now;
                eprintln!(
                    "trace: t {:.4} s dt {:.3e} p_w {:.4} MPa cuts {} passes {} cg {} broken {}+{} refactors {} fracture {} joints, {:.1} s ({} s)",
                    s.flow.time,
                    s.dt,
                    s.flow.well_pressure / 1e6,
                    s.cuts,
                    s.mech.passes,
                    s.mech.cg_iterations,
                    s.mech.broken_tension,
                    s.mech.broken_shear,
                    s.mech.refactors,
                    frac.joints,
                    t0.elapsed().as_secs_f64(),
                    parts.join(", ")
                );
            }
            let b = s.flow.balance;
            let err = b.error().abs() / b.gross_injected.max(f64::MIN_POSITIVE);
            st.rows.push(Row {
                time: s.flow.time,
                stage: si,
                well_pressure: s.flow.well_pressure,
                rate: s.flow.rate,
                injected: b.injected,
                balance_error: err,
                dt: s.dt,
                iterations: s.mech.passes,
                cg: s.mech.cg_iterations,
                frac,
            });
            bar.set_position((1000.0 * s.flow.time / total.max(1e-12)) as u64);
            bar.set_message(format!(
                "{sname}: t {:.1} s, p_w {:.2} MPa, fracture {} joints",
                s.flow.time,
                s.flow.well_pressure / 1e6,
                frac.joints
            ));
            while st.next_output < outputs.len() && outputs[st.next_output] <= s.flow.time + 1e-9 {
                series.write(s.flow.time, &cp, &mut st.vtu_times)?;
                // The time series so far, so that a run that is stopped keeps it.
                write_text(&dir.join("timeseries.csv"), &csv(&st.rows))?;
                st.next_output += 1;
            }
            // The well pressure's change only: knots that a new fracture joint connects
            // jump from P0 to the well pressure in one step whatever its length.
            let dp = (s.flow.well_pressure - w0).abs();
            let mut f = if dp > 0.0 {
                (dp_target / dp).clamp(0.5, 2.0)
            } else {
                2.0
            };
            if s.cuts > 0 {
                f = f.min(0.5);
            }
            st.dt = (s.dt * f).clamp(dt_min, dt_max);
            if last_checkpoint.elapsed().as_secs_f64() >= every {
                let seconds = (t_run.elapsed().as_secs_f64(), t0.elapsed().as_secs_f64());
                checkpoint::write(dir, case_id, |w| {
                    st.encode(w, seconds);
                    cp.checkpoint(w);
                })?;
                last_checkpoint = Instant::now();
            }
        }
        st.stage += 1;
        if let Some(next) = stages.get(st.stage) {
            st.stage_end = cp.flow.time() + next.duration();
            st.dt = FIRST_STEP;
        }
    }
    bar.finish_and_clear();
    timing.push((
        "stage 3, schedule".into(),
        st.seconds_before.1 + t0.elapsed().as_secs_f64(),
    ));
    write_text(&dir.join("timeseries.csv"), &csv(&st.rows))?;
    let max_balance = st.rows.iter().map(|r| r.balance_error).fold(0.0, f64::max);
    let report = super::xlot_report::write(
        dir,
        c,
        &rows_view(&st.rows),
        &timing,
        max_balance,
        st.seconds_before.0 + t_run.elapsed().as_secs_f64(),
        failure_msg.as_deref(),
    )?;
    out.say(report);
    if let Some(msg) = failure_msg {
        return Err(CliError::Failed(msg));
    }
    write_text(&dir.join("status.txt"), "complete\n")?;
    // A complete run has nothing to resume.
    let _ = std::fs::remove_file(dir.join(checkpoint::FILE));
    out.say(format!(
        "wrote {}: timeseries.csv, summary.json, report.md, pressure.png, blocks.pvd, joints.pvd ({} output times)",
        dir.display(),
        st.vtu_times.len()
    ));
    Ok(())
}

/// The rows as the report sees them.
fn rows_view(rows: &[Row]) -> Vec<super::xlot_report::Sample> {
    rows.iter()
        .map(|r| super::xlot_report::Sample {
            time: r.time,
            well_pressure: r.well_pressure,
            rate: r.rate,
            injected: r.injected,
            frac: r.frac,
        })
        .collect()
}

/// The next step's length (s) with `left` (s) to the stage's end and `dt` (s) the
/// adaptive step: `dt`, or a step that lands on the end without leaving a sliver. Up to
/// 1.5 `dt` left is one step; up to 2 `dt`, two halves. Measured on the small model of
/// `examples/sensitivity` with a shut-in: a sliver step at the stage's end broke joints
/// that the steps around it did not (a 5.5 ms step ending a 2 s shut-in broke 424 in 35
/// passes after steps of 0.24 s that broke none; a 10 ms step ending a 0.3 s shut-in
/// broke 33 and raised the well pressure by 0.84 MPa). Landing this way, the last steps
/// broke 0 and 4 joints and the pressure went on falling.
fn landing_step(left: f64, dt: f64) -> f64 {
    if left <= 1.5 * dt {
        left
    } else if left < 2.0 * dt {
        0.5 * left
    } else {
        dt
    }
}

#[cfg(test)]
mod tests {
    use super::landing_step;

    /// Stepping to a stage's end with a fixed adaptive step: the steps add up to the
    /// stage, none is longer than 1.5 `dt`, and only a stage shorter than `dt / 2`
    /// gives a step under `dt / 2`.
    #[test]
    fn steps_land_on_the_stage_end_without_a_sliver() {
        let dt = 0.1;
        for k in 1..400 {
            let stage = 0.00731 * k as f64;
            let (mut t, mut steps) = (0.0, Vec::new());
            while stage - t > 1e-12 {
                let h = landing_step(stage - t, dt);
                steps.push(h);
                t += h;
            }
            assert!((t - stage).abs() < 1e-12, "{stage}: ended at {t}");
            assert!(
                steps.iter().all(|&h| h <= 1.5 * dt + 1e-15),
                "{stage}: {steps:?}"
            );
            if stage >= 0.5 * dt {
                assert!(
                    steps.iter().all(|&h| h >= 0.5 * dt - 1e-15),
                    "{stage}: {steps:?}"
                );
            }
        }
    }
}
