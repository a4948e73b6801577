//! What `blockfrac run` does after each step of the schedule: a row of the time series,
//! the progress bar, the ParaView series at the output times (with the time series so
//! far, so that a run that is stopped keeps it), the checkpoint when one is due, and with
//! `BLOCKFRAC_TRACE=1` one line per accepted step on stderr.
//!
//! The observer keeps the driver's checkpoint interval itself and has the driver offer
//! a checkpoint after every step: one is due once the interval (`--checkpoint-every`,
//! wall clock) has passed since the last or the schedule's start, or at once when a
//! signal asked the run to stop (`interrupt`), which it then does. A checkpoint writes,
//! each atomically, the live outputs (`timeseries.csv` and `pressure.png` so far, for
//! watching a run), `status.txt` (`incomplete: running at t = T s of END s`, simulated
//! time; not when stopping) and then `checkpoint.bin`.

use std::path::Path;
use std::time::Instant;

use blockfrac_case::Case;
use blockfrac_sim::coupling::{fracture_geometry, in_fracture, Coupled, FractureGeometry};
use blockfrac_sim::driver::{Driver, Observer, Progress, StepDone, StepFailure};
use blockfrac_sim::flow::Stage;
use blockfrac_sim::BlockModel;

use super::interrupt;
use super::record::{csv, output_times, rows_view, Row, RunState};
use super::series::Series;
use crate::commands::{checkpoint, write_text, xlot_report, CliError};

/// The observer of a run (module docs).
pub(super) struct RunObserver<'a> {
    case: &'a Case,
    model: &'a BlockModel,
    dir: &'a Path,
    case_id: &'a checkpoint::CaseId,
    series: Series<'a>,
    on_boundary: Vec<bool>,
    sh_dir: [f64; 3],
    axis: [f64; 3],
    outputs: Vec<f64>,
    total: f64,
    bar: indicatif::ProgressBar,
    trace: bool,
    profile: [f64; blockfrac_sim::profile::PARTS],
    stage_names: Vec<String>,
    /// When this session's run and its schedule started.
    started: (Instant, Instant),
    /// Wall-clock time between checkpoints, s (the driver's, taken by
    /// [`RunObserver::run`]).
    every: f64,
    /// When the last checkpoint was written (or this session's schedule started).
    last_checkpoint: Instant,
    /// The run's state.
    pub state: RunState,
}

impl<'a> RunObserver<'a> {
    /// The observer of case `c`'s run on `model`, writing into `dir`, with no state yet
    /// (give it a checkpoint's, or [`RunObserver::start`] a fresh one). `on_boundary`:
    /// the joints on an outer face (`FlowNetwork::joints_on_boundary`); `started`: when
    /// this session's run and its schedule began (for the wall-clock times a checkpoint
    /// keeps).
    pub fn new(
        c: &'a Case,
        model: &'a BlockModel,
        on_boundary: Vec<bool>,
        dir: &'a Path,
        case_id: &'a checkpoint::CaseId,
        quiet: bool,
        started: (Instant, Instant),
    ) -> RunObserver<'a> {
        let bar = if quiet {
            indicatif::ProgressBar::hidden()
        } else {
            indicatif::ProgressBar::new(1000)
        };
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {msg} [{elapsed_precise}, ETA {eta}]",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        let stage_names = (0..c.schedule.len())
            .map(|i| {
                c.schedule[i]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("stage {}", i + 1))
            })
            .collect();
        RunObserver {
            case: c,
            model,
            dir,
            case_id,
            series: Series { dir, model },
            on_boundary,
            sh_dir: crate::commands::xlot_report::horizontal_stresses(c).2,
            axis: c.borehole().axis,
            outputs: output_times(c),
            total: c.total_duration(),
            bar,
            trace: std::env::var_os("BLOCKFRAC_TRACE").is_some(),
            profile: blockfrac_sim::profile::seconds(),
            stage_names,
            started,
            every: f64::INFINITY,
            last_checkpoint: started.1,
            state: RunState {
                progress: Progress {
                    stage: 0,
                    stage_end: 0.0,
                    dt: 0.0,
                },
                next_output: 0,
                vtu_times: Vec::new(),
                rows: Vec::new(),
                seconds_before: (0.0, 0.0),
            },
        }
    }

    /// A fresh run's state at `progress`: the first row of the time series (t = 0, the
    /// well at `p_w0`, Pa) and the VTU pair at t = 0 written.
    pub fn start(&mut self, cp: &Coupled, progress: Progress, p_w0: f64) -> Result<(), CliError> {
        let frac = self.geometry(cp);
        self.state.progress = progress;
        self.state.rows = vec![Row {
            time: 0.0,
            stage: 0,
            well_pressure: p_w0,
            rate: 0.0,
            injected: 0.0,
            balance_error: 0.0,
            dt: 0.0,
            iterations: 0,
            cg: 0,
            frac,
            leaked: 0.0,
        }];
        self.series.write(0.0, cp, &mut self.state.vtu_times)
    }

    /// The name of stage `i` of the schedule (the case's, or "stage i+1").
    pub fn stage_name(&self, i: usize) -> &str {
        &self.stage_names[i]
    }

    /// The fracture of the coupled model's current state.
    fn geometry(&self, cp: &Coupled) -> FractureGeometry {
        self.geometry_with(cp, &cp.joint_apertures())
    }

    /// [`RunObserver::geometry`] with the joints' apertures `a` (m) already computed.
    fn geometry_with(&self, cp: &Coupled, a: &[f64]) -> FractureGeometry {
        fracture_geometry(
            self.model,
            cp.mech.joint_states(),
            a,
            |j| cp.params()[j].a0,
            self.sh_dir,
            self.axis,
            &self.on_boundary,
        )
    }

    /// `fracture.png`: the fracture of the coupled model's current state seen normal to
    /// its mean plane (`fracture_map`).
    pub fn write_fracture_map(&self, cp: &Coupled) -> Result<(), CliError> {
        let apertures = cp.joint_apertures();
        let geometry = self.geometry_with(cp, &apertures);
        let states = cp.mech.joint_states();
        let joints: Vec<usize> = (0..self.model.joints.len())
            .filter(|&j| in_fracture(&states[j], apertures[j], cp.params()[j].a0))
            .collect();
        let fracture = super::fracture_map::Fracture {
            geometry: &geometry,
            joints: &joints,
            apertures: &apertures,
            sigma_h: self.sh_dir,
            axis: self.axis,
            radius: self.case.borehole().radius,
            time: cp.flow.time(),
        };
        super::fracture_map::write(&self.dir.join("fracture.png"), self.model, &fracture)
    }

    /// Run the schedule from where the state stands, with `driver` (the observer keeps
    /// its checkpoint interval: module docs).
    pub fn run(
        &mut self,
        driver: &Driver,
        cp: &mut Coupled,
        stages: &[Stage],
    ) -> Result<Result<(), StepFailure>, CliError> {
        self.every = driver.checkpoint_every;
        self.last_checkpoint = Instant::now();
        let every_step = Driver {
            checkpoint_every: 0.0,
            ..*driver
        };
        let mut at = self.state.progress;
        let outcome = every_step.run(cp, stages, &mut at, self);
        self.state.progress = at;
        self.bar.finish_and_clear();
        outcome
    }

    fn trace_step(&mut self, done: &StepDone, frac: &FractureGeometry) {
        let now = blockfrac_sim::profile::seconds();
        let parts: Vec<String> = (0..now.len())
            .map(|i| {
                format!(
                    "{} {:.1}",
                    blockfrac_sim::profile::NAMES[i],
                    now[i] - self.profile[i]
                )
            })
            .collect();
        self.profile = now;
        let s = done.step;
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
            self.started.1.elapsed().as_secs_f64(),
            parts.join(", ")
        );
    }
}

impl Observer for RunObserver<'_> {
    type Error = CliError;

    fn step(&mut self, cp: &Coupled, done: &StepDone) -> Result<(), CliError> {
        let frac = self.geometry(cp);
        if self.trace {
            self.trace_step(done, &frac);
        }
        let s = done.step;
        let b = s.flow.balance;
        let err = b.error().abs() / b.gross_injected.max(f64::MIN_POSITIVE);
        let st = &mut self.state;
        st.rows.push(Row {
            time: s.flow.time,
            stage: done.stage,
            well_pressure: s.flow.well_pressure,
            rate: s.flow.rate,
            injected: b.injected,
            balance_error: err,
            dt: s.dt,
            iterations: s.mech.passes,
            cg: s.mech.cg_iterations,
            frac,
            leaked: b.leaked,
        });
        self.bar
            .set_position((1000.0 * s.flow.time / self.total.max(1e-12)) as u64);
        self.bar.set_message(format!(
            "{}: t {:.1} s, p_w {:.2} MPa, fracture {} joints",
            self.stage_names[done.stage],
            s.flow.time,
            s.flow.well_pressure / 1e6,
            frac.joints
        ));
        while st.next_output < self.outputs.len()
            && self.outputs[st.next_output] <= s.flow.time + 1e-9
        {
            self.series.write(s.flow.time, cp, &mut st.vtu_times)?;
            write_text(&self.dir.join("timeseries.csv"), &csv(&st.rows))?;
            st.next_output += 1;
        }
        Ok(())
    }

    fn checkpoint(&mut self, cp: &Coupled, at: &Progress) -> Result<(), CliError> {
        let stop = interrupt::requested();
        if stop.is_none() && self.last_checkpoint.elapsed().as_secs_f64() < self.every {
            return Ok(());
        }
        let st = &mut self.state;
        st.progress = *at;
        let seconds = (
            self.started.0.elapsed().as_secs_f64(),
            self.started.1.elapsed().as_secs_f64(),
        );
        let time = cp.flow.time();
        write_text(&self.dir.join("timeseries.csv"), &csv(&st.rows))?;
        xlot_report::live_pressure_plot(self.dir, self.case, &rows_view(&st.rows))?;
        if stop.is_none() {
            let status = format!(
                "incomplete: running at t = {time:.3} s of {:.3} s\n",
                self.total
            );
            write_text(&self.dir.join("status.txt"), &status)?;
        }
        checkpoint::write(self.dir, self.case_id, |w| {
            st.encode(w, seconds);
            cp.checkpoint(w);
        })?;
        self.last_checkpoint = Instant::now();
        match stop {
            None => Ok(()),
            Some(signal) => {
                self.bar.suspend(|| {
                    eprintln!(
                        "{}: stopped at t = {time:.3} s, checkpoint written",
                        interrupt::name(signal)
                    );
                });
                Err(CliError::Interrupted {
                    signal,
                    dir: self.dir.to_path_buf(),
                })
            }
        }
    }
}
