//! The fracturing part of `blockfrac bench`: the reference model brought to breakdown by
//! its schedule, as `blockfrac run` does it (same set-up, same adaptive step), then a
//! fixed number of steps from the first step that breaks a joint. Per step: the
//! break-and-resolve passes, CG iterations, time per CG iteration, coarse
//! refactorisations and updates and their time, the flow's time, the step's wall time;
//! then the median and 90th percentile of the steps' wall time.
//!
//! The steps are the same for every version of the code as long as the physics is (the
//! run is deterministic); a faster solver that changes a step's equilibrium within the
//! tolerance can change later steps' lengths, which the table shows.

use std::path::Path;
use std::time::Instant;

use blockfrac_sim::coupling::Coupled;
use blockfrac_sim::driver::{Driver, Observer, StepDone};
use blockfrac_sim::profile::{self, Part, PARTS};

use super::super::run::{coupled_model, properties_and_model, stepping};
use super::super::{load_case, stages, CliError, Console};
use super::{median, percentile};

/// One timed step.
struct Timed {
    time: f64,
    dt: f64,
    well_pressure: f64,
    passes: usize,
    cg: usize,
    refactors: usize,
    updates: usize,
    broken: usize,
    /// Seconds in each [`Part`] during the step.
    parts: [f64; PARTS],
    seconds: f64,
}

/// Records the steps from the first that breaks a joint, and stops the run after
/// `limit` of them.
struct StepTimer {
    limit: usize,
    steps: Vec<Timed>,
    /// Wall time from the start of the schedule to the start of the first timed step, s.
    to_breakdown: f64,
    started: Instant,
    last: Instant,
    profile: [f64; PARTS],
}

/// The timer's way of stopping the run once it has its steps.
struct Enough;

impl Observer for StepTimer {
    type Error = Enough;

    fn step(&mut self, _cp: &Coupled, done: &StepDone) -> Result<(), Enough> {
        let now = profile::seconds();
        let s = done.step;
        let broken = s.mech.broken_tension + s.mech.broken_shear;
        if self.steps.is_empty() && broken == 0 {
            self.profile = now;
            self.last = Instant::now();
            return Ok(());
        }
        if self.steps.is_empty() {
            self.to_breakdown = (self.last - self.started).as_secs_f64();
        }
        self.steps.push(Timed {
            time: s.flow.time,
            dt: s.dt,
            well_pressure: s.flow.well_pressure,
            passes: s.mech.passes,
            cg: s.mech.cg_iterations,
            refactors: s.mech.refactors,
            updates: s.mech.coarse_updates,
            broken,
            parts: std::array::from_fn(|i| now[i] - self.profile[i]),
            seconds: self.last.elapsed().as_secs_f64(),
        });
        self.profile = now;
        self.last = Instant::now();
        if self.steps.len() >= self.limit {
            Err(Enough)
        } else {
            Ok(())
        }
    }
}

/// Run the fracturing bench on `case` (`None`: the embedded reference case) for `steps`
/// steps from breakdown.
pub fn run(case: Option<&Path>, steps: usize, out: &Console) -> Result<(), CliError> {
    let c = load_case(case)?;
    let t0 = Instant::now();
    let (props, m) = properties_and_model(&c, out)?;
    let model = &m.blocks;
    let (mut cp, _) = coupled_model(&c, model, &props, out)?;
    let set_up = t0.elapsed().as_secs_f64();
    let stages = stages(&c);
    let driver = Driver {
        stepping: stepping(&c),
        checkpoint_every: f64::INFINITY,
    };
    let mut at = driver.start(&stages, cp.flow.time());
    let now = Instant::now();
    let mut timer = StepTimer {
        limit: steps.max(1),
        steps: Vec::new(),
        to_breakdown: 0.0,
        started: now,
        last: now,
        profile: profile::seconds(),
    };
    let outcome = driver.run(&mut cp, &stages, &mut at, &mut timer);
    if let Ok(Err(f)) = outcome {
        return Err(CliError::Failed(format!(
            "the bench's run failed at t = {:.3} s: {}",
            f.time, f.error
        )));
    }
    print(&timer, set_up);
    if timer.steps.len() < steps {
        return Err(CliError::Failed(format!(
            "the schedule ended after {} of the {steps} steps from breakdown",
            timer.steps.len()
        )));
    }
    Ok(())
}

fn print(timer: &StepTimer, set_up: f64) {
    println!(
        "fracturing: set-up (mesh, model, stages 1 and 2) {set_up:.1} s; schedule to breakdown {:.1} s",
        timer.to_breakdown
    );
    println!(
        "  {:>8} {:>9} {:>8} {:>6} {:>6} {:>5} {:>8} {:>8} {:>8} {:>7} {:>8} {:>6} {:>7} {:>7}",
        "t s",
        "dt s",
        "p_w MPa",
        "broken",
        "passes",
        "CG",
        "ms/CG",
        "refactor",
        "s",
        "updates",
        "s",
        "flow s",
        "other s",
        "step s"
    );
    let part = |p: Part| p as usize;
    let counted = [Part::Cg, Part::Coarse, Part::CoarseUpdate, Part::Flow];
    for s in &timer.steps {
        let known: f64 = counted.iter().map(|&p| s.parts[part(p)]).sum();
        println!(
            "  {:>8.3} {:>9.3e} {:>8.3} {:>6} {:>6} {:>5} {:>8.1} {:>8} {:>8.2} {:>7} {:>8.3} {:>6.2} {:>7.2} {:>7.2}",
            s.time,
            s.dt,
            s.well_pressure / 1e6,
            s.broken,
            s.passes,
            s.cg,
            1e3 * s.parts[part(Part::Cg)] / s.cg.max(1) as f64,
            s.refactors,
            s.parts[part(Part::Coarse)],
            s.updates,
            s.parts[part(Part::CoarseUpdate)],
            s.parts[part(Part::Flow)],
            (s.seconds - known).max(0.0),
            s.seconds
        );
    }
    let mut step_s: Vec<f64> = timer.steps.iter().map(|s| s.seconds).collect();
    let mut per_it: Vec<f64> = timer
        .steps
        .iter()
        .filter(|s| s.cg > 0)
        .map(|s| 1e3 * s.parts[part(Part::Cg)] / s.cg as f64)
        .collect();
    let sum = |f: &dyn Fn(&Timed) -> f64| timer.steps.iter().map(f).sum::<f64>();
    let refactors = sum(&|s| s.refactors as f64);
    let updates = sum(&|s| s.updates as f64);
    let total: f64 = step_s.iter().sum();
    println!(
        "  {} steps from breakdown, {total:.1} s: median step {:.2} s, 90th percentile {:.2} s; median {:.1} ms per CG iteration",
        step_s.len(),
        median(&mut step_s),
        percentile(&mut step_s, 0.9),
        median(&mut per_it),
    );
    println!(
        "  coarse level: {refactors} refactorisations, {:.3} s each; {updates} updates, {:.3} s each",
        sum(&|s| s.parts[part(Part::Coarse)]) / refactors.max(1.0),
        sum(&|s| s.parts[part(Part::CoarseUpdate)]) / updates.max(1.0),
    );
}
