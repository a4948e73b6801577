//! The coupled run's driver: the one loop that takes a coupled model through a schedule.
//! `blockfrac run`, the propagation verification and the tests call it; the callers
//! only set the model up and say what to do after each step ([`Observer`]).
//!
//! A run is (1) the in-situ stress in equilibrium, (2) the borehole excavated and
//! equilibrated with the wall at the initial well pressure (joints may break), the cased
//! wall then held by its casing ([`wellbore`]), and (3) the schedule: stages of rate or
//! pressure control ([`crate::flow::Stage`]), each stepped to its end ([`Driver::run`]).
//!
//! Within a stage every step is a [`Coupled::step`] (which halves a step that does not
//! settle). Its length follows the [`Stepping`]:
//! - [`Stepping::Adaptive`]: the step grows or shrinks by a factor in [0.5, 2] to aim at a
//!   change of the well pressure per step, `f = clamp(dp_target / |dp|, 0.5, 2)` (2 when
//!   the pressure did not change), at most 0.5 after a step that needed cuts, the result
//!   clamped to `[min, max]`; every stage starts at `first`. Near the stage's end the
//!   step lands on it without leaving a sliver ([`landing_step`]).
//! - [`Stepping::Remainder`]: every step tries the whole rest of the stage.
//!
//! A stage is done when less than `1e-9 max(|end|, 1)` s of it is left. Where the run
//! stands between steps is a [`Progress`] (stage, its end, the next step), which a
//! checkpoint stores so that a resumed run repeats the uninterrupted one bit for bit;
//! [`Observer::checkpoint`] is called once `checkpoint_every` seconds of wall-clock time
//! have passed since the last one, after the step's length is updated.

use std::time::Instant;

use crate::checkpoint::{CheckpointError, Reader, Writer};
use crate::coupling::{Coupled, CoupledStep, CouplingError};
use crate::flow::{Stage, WellControl};
use crate::joint::JointParams;
use crate::mech::fracture::{FailureSettings, FailureStats};
use crate::mech::pcg::CgStats;
use crate::mech::{MechError, MechInput, Mechanics};
use crate::model::BlockModel;

/// How the length of the next step is chosen within a stage (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stepping {
    /// Every step tries the whole rest of the stage.
    Remainder,
    /// The adaptive step aiming at a change of the well pressure per step.
    Adaptive(AdaptiveStep),
}

/// Bounds and aim of the adaptive step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveStep {
    /// The first step of every stage, s.
    pub first: f64,
    /// The shortest step, s.
    pub min: f64,
    /// The longest step, s.
    pub max: f64,
    /// Change of the well pressure per step aimed at, Pa (> 0).
    pub pressure_change: f64,
}

impl AdaptiveStep {
    /// The next step (s) after step `s`, which changed the well pressure from `p_before`
    /// (Pa).
    fn next(&self, s: &CoupledStep, p_before: f64) -> f64 {
        // The well pressure's change only: knots that a new fracture joint connects
        // jump from P0 to the well pressure in one step whatever its length.
        let dp = (s.flow.well_pressure - p_before).abs();
        let mut f = if dp > 0.0 {
            (self.pressure_change / dp).clamp(0.5, 2.0)
        } else {
            2.0
        };
        if s.cuts > 0 {
            f = f.min(0.5);
        }
        (s.dt * f).clamp(self.min, self.max)
    }
}

/// Where a run stands between two steps: all the driver needs, besides the coupled
/// model, to go on as the uninterrupted run would.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// The stage under way (index into the schedule; the schedule's length when done).
    pub stage: usize,
    /// Its end, s from the start of the schedule.
    pub stage_end: f64,
    /// The next step's length, s (unused with [`Stepping::Remainder`]).
    pub dt: f64,
}

impl Progress {
    /// Append to a checkpoint.
    pub fn encode(&self, w: &mut Writer) {
        w.usize(self.stage);
        w.f64(self.stage_end);
        w.f64(self.dt);
    }

    /// Read what [`Progress::encode`] wrote.
    pub fn decode(r: &mut Reader) -> Result<Progress, CheckpointError> {
        Ok(Progress {
            stage: r.usize("stage")?,
            stage_end: r.f64("stage end")?,
            dt: r.f64("time step")?,
        })
    }
}

/// An accepted step, as the observer sees it.
#[derive(Clone, Copy, Debug)]
pub struct StepDone<'a> {
    /// The stage it belongs to (index into the schedule).
    pub stage: usize,
    /// What the coupled step did.
    pub step: &'a CoupledStep,
}

/// A step that failed: the run stops there, its state that of the last accepted step.
#[derive(Debug)]
pub struct StepFailure {
    /// The stage (index into the schedule).
    pub stage: usize,
    /// The time of the last accepted step, s.
    pub time: f64,
    /// Why.
    pub error: CouplingError,
}

/// What the driver calls as the run goes.
pub trait Observer {
    /// The error an observer can stop the run with (a file that cannot be written).
    type Error;
    /// After each accepted step.
    fn step(&mut self, cp: &Coupled, done: &StepDone) -> Result<(), Self::Error>;
    /// When a checkpoint is due (`at` is where the run stands: the next step's length is
    /// updated). The default writes none.
    fn checkpoint(&mut self, _cp: &Coupled, _at: &Progress) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// The driver of a coupled run's schedule (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Driver {
    /// How steps are chosen.
    pub stepping: Stepping,
    /// Wall-clock time between checkpoints, s (0: after every step; infinite: never).
    pub checkpoint_every: f64,
}

impl Driver {
    /// The first step of a stage, s.
    fn first_step(&self) -> f64 {
        match self.stepping {
            Stepping::Adaptive(a) => a.first,
            Stepping::Remainder => 0.0,
        }
    }

    /// Where a run of `stages` stands at its start, with the coupled model at `time`
    /// (s).
    pub fn start(&self, stages: &[Stage], time: f64) -> Progress {
        Progress {
            stage: 0,
            stage_end: time + stages.first().map_or(0.0, Stage::duration),
            dt: self.first_step(),
        }
    }

    /// Run the stages of `stages` from `at` to the end of the schedule. `Ok(Err(..))`: a
    /// step failed and the run stopped there; `Err`: the observer stopped it.
    pub fn run<O: Observer>(
        &self,
        cp: &mut Coupled,
        stages: &[Stage],
        at: &mut Progress,
        observer: &mut O,
    ) -> Result<Result<(), StepFailure>, O::Error> {
        let mut last_checkpoint = Instant::now();
        while at.stage < stages.len() {
            let control = stages[at.stage].control();
            if let Err(f) = self.advance(cp, control, at, observer, &mut last_checkpoint)? {
                return Ok(Err(f));
            }
            at.stage += 1;
            if let Some(next) = stages.get(at.stage) {
                at.stage_end = cp.flow.time() + next.duration();
                at.dt = self.first_step();
            }
        }
        Ok(Ok(()))
    }

    /// Step the stage `at.stage` under `control` to its end `at.stage_end`.
    fn advance<O: Observer>(
        &self,
        cp: &mut Coupled,
        control: WellControl,
        at: &mut Progress,
        observer: &mut O,
        last_checkpoint: &mut Instant,
    ) -> Result<Result<(), StepFailure>, O::Error> {
        loop {
            let end = at.stage_end;
            let left = end - cp.flow.time();
            if left <= 1e-9 * end.abs().max(1.0) {
                return Ok(Ok(()));
            }
            let h = match self.stepping {
                Stepping::Adaptive(_) => landing_step(left, at.dt),
                Stepping::Remainder => left,
            };
            let p_before = cp.flow.well_pressure();
            let s = match cp.step(h, control) {
                Ok(s) => s,
                Err(error) => {
                    return Ok(Err(StepFailure {
                        stage: at.stage,
                        time: cp.flow.time(),
                        error,
                    }))
                }
            };
            observer.step(
                cp,
                &StepDone {
                    stage: at.stage,
                    step: &s,
                },
            )?;
            if let Stepping::Adaptive(a) = self.stepping {
                at.dt = a.next(&s, p_before);
            }
            if last_checkpoint.elapsed().as_secs_f64() >= self.checkpoint_every {
                observer.checkpoint(cp, at)?;
                *last_checkpoint = Instant::now();
            }
        }
    }

    /// Step the coupled model under `control` to the time `end` (s), each step the whole
    /// rest ([`Stepping::Remainder`] whatever `self.stepping`), with no checkpoints: the
    /// verification cases' runs to their sampling times.
    pub fn advance_to<O: Observer>(
        cp: &mut Coupled,
        control: WellControl,
        end: f64,
        observer: &mut O,
    ) -> Result<Result<(), StepFailure>, O::Error> {
        let driver = Driver {
            stepping: Stepping::Remainder,
            checkpoint_every: f64::INFINITY,
        };
        let mut at = Progress {
            stage: 0,
            stage_end: end,
            dt: 0.0,
        };
        driver.advance(cp, control, &mut at, observer, &mut Instant::now())
    }
}

/// The next step's length (s) with `left` (s) to the stage's end and `dt` (s) the
/// adaptive step: `dt`, or a step that lands on the end without leaving a sliver. Up to
/// 1.5 `dt` left is one step; up to 2 `dt`, two halves (a sliver step at a stage's end
/// breaks joints that the steps around it do not).
pub fn landing_step(left: f64, dt: f64) -> f64 {
    if left <= 1.5 * dt {
        left
    } else if left < 2.0 * dt {
        0.5 * left
    } else {
        dt
    }
}

/// What stages 1 and 2 of a wellbore run did ([`wellbore`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WellboreSetUp {
    /// The in-situ solve.
    pub in_situ: CgStats,
    /// The excavation's break-and-resolve call.
    pub excavation: FailureStats,
    /// Wall-clock time of stage 1 and of stage 2, s.
    pub seconds: [f64; 2],
}

/// Stages 1 and 2 of a wellbore run: the mechanics of `input` solved for the in-situ
/// state with every joint intact, the joints given their laws `params`, the borehole
/// excavated with the wall at `well_pressure` (Pa, compression-positive) and
/// equilibrated with joint failure under `failure`, and the cased wall cemented.
pub fn wellbore(
    model: &BlockModel,
    input: &MechInput,
    params: Vec<JointParams>,
    well_pressure: f64,
    failure: &FailureSettings,
) -> Result<(Mechanics, WellboreSetUp), MechError> {
    let t0 = Instant::now();
    let mut mech = Mechanics::new(model, input, &vec![false; model.joints.len()])?;
    let in_situ = mech.solve(model)?;
    let stage1 = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    mech.set_joint_params(model, params)?;
    mech.excavate(model, well_pressure)?;
    let excavation = mech.solve_with_failure(model, failure)?;
    mech.cement_casing(model)?;
    let set_up = WellboreSetUp {
        in_situ,
        excavation,
        seconds: [stage1, t0.elapsed().as_secs_f64()],
    };
    Ok((mech, set_up))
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
