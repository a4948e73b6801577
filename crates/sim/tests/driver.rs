//! The coupled-run driver (`sim::driver`) on the small borehole before breakdown: stages
//! stepped to their ends, the adaptive step's bounds, the checkpoint cadence, a run
//! stopped by its observer, and the verification cases' `advance_to`.

use blockfrac_sim::coupling::{Coupled, Settings};
use blockfrac_sim::driver::{
    wellbore, AdaptiveStep, Driver, Observer, Progress, StepDone, Stepping,
};
use blockfrac_sim::flow::{FlowNetwork, OuterBoundary, Stage, WellControl};
use blockfrac_sim::joint::JointParams;
use blockfrac_sim::mech::fracture::FailureSettings;
use blockfrac_sim::testing::{mech_input, model_of, small_borehole, water, KIRSCH_STRESS};
use blockfrac_sim::BlockModel;

const MPA: f64 = 1e6;

/// The small borehole excavated at P0 = 20 MPa under the Kirsch stresses, T = 5 MPa, its
/// flow drained at P0 on its sides, ready for the schedule.
fn coupled(model: &BlockModel) -> Coupled<'_> {
    let input = mech_input(100.0, KIRSCH_STRESS, 20.0 * MPA);
    let params = (0..model.joints.len())
        .map(|j| {
            let (kn, ks) = input.joints.of(model, j);
            JointParams::new(kn, ks, 5.0 * MPA, 25.0 * MPA, 35f64.to_radians())
        })
        .collect();
    let failure = FailureSettings::coupled();
    let (mech, set_up) = wellbore(model, &input, params, 20.0 * MPA, &failure).unwrap();
    assert!(set_up.excavation.passes >= 1);
    let net = FlowNetwork::from_model(model).unwrap();
    // The whole wall is open hole: its top and bottom faces carry no flow.
    let mut sides = [OuterBoundary::Drained; 6];
    sides[4] = OuterBoundary::NoFlow;
    sides[5] = OuterBoundary::NoFlow;
    let flow = water(20.0 * MPA, 0.01, sides);
    let settings = Settings {
        failure,
        ..Settings::default()
    };
    Coupled::new(model, mech, net, flow, true, settings).unwrap()
}

/// Records every step (stage, end time, length) and counts the checkpoints; stops the
/// run with an error after `stop_after` steps.
#[derive(Default)]
struct Record {
    steps: Vec<(usize, f64, f64)>,
    checkpoints: Vec<Progress>,
    stop_after: Option<usize>,
}

impl Observer for Record {
    type Error = String;

    fn step(&mut self, cp: &Coupled, done: &StepDone) -> Result<(), String> {
        assert_eq!(cp.flow.time(), done.step.flow.time);
        self.steps
            .push((done.stage, done.step.flow.time, done.step.dt));
        match self.stop_after {
            Some(n) if self.steps.len() >= n => Err(format!("stopped after {n} steps")),
            _ => Ok(()),
        }
    }

    fn checkpoint(&mut self, _: &Coupled, at: &Progress) -> Result<(), String> {
        self.checkpoints.push(*at);
        Ok(())
    }
}

const STEP: AdaptiveStep = AdaptiveStep {
    first: 0.05,
    min: 1e-4,
    max: 10.0,
    pressure_change: 0.25 * MPA,
};

/// Two stages (an injection short of breakdown, a shut-in) stepped adaptively: every
/// stage ends on its end time, the steps follow their stages in order, none is longer
/// than 1.5 times the adaptive step's bound of 2 per step, and with `checkpoint_every`
/// 0 a checkpoint is due after every step, at the progress the run then stands at.
#[test]
fn stages_end_on_their_end_times_with_a_checkpoint_after_every_step() {
    let model = model_of(&small_borehole()).unwrap();
    let mut cp = coupled(&model);
    let stages = [
        Stage::Rate {
            rate: 2e-5,
            duration: 0.4,
        },
        Stage::Rate {
            rate: 0.0,
            duration: 0.3,
        },
    ];
    let driver = Driver {
        stepping: Stepping::Adaptive(STEP),
        checkpoint_every: 0.0,
    };
    let mut at = driver.start(&stages, cp.flow.time());
    assert_eq!(at.stage_end, 0.4);
    let mut rec = Record::default();
    driver
        .run(&mut cp, &stages, &mut at, &mut rec)
        .unwrap()
        .unwrap();
    assert_eq!(at.stage, 2);
    let end_of = |stage: usize| rec.steps.iter().rfind(|s| s.0 == stage).unwrap().1;
    assert!(
        (end_of(0) - 0.4).abs() < 1e-9,
        "stage 1 ends at {}",
        end_of(0)
    );
    assert!(
        (end_of(1) - 0.7).abs() < 1e-9,
        "stage 2 ends at {}",
        end_of(1)
    );
    assert!(rec
        .steps
        .windows(2)
        .all(|w| w[0].0 <= w[1].0 && w[0].1 < w[1].1));
    for (i, s) in rec.steps.iter().enumerate() {
        let first = i == 0 || rec.steps[i - 1].0 != s.0;
        let bound = if first {
            STEP.first
        } else {
            2.0 * rec.steps[i - 1].2
        };
        assert!(
            s.2 <= 1.5 * bound + 1e-12,
            "step {i}: {s:?} against {bound}"
        );
    }
    assert_eq!(rec.checkpoints.len(), rec.steps.len());
    assert!(rec
        .checkpoints
        .iter()
        .all(|p| p.dt >= STEP.min && p.dt <= STEP.max));
}

/// An observer's error stops the run at once, the coupled model at that step; the
/// verification cases' `advance_to` steps to its end time with the whole remainder.
#[test]
fn an_observer_stops_the_run_and_advance_to_lands_on_its_time() {
    let model = model_of(&small_borehole()).unwrap();
    let mut cp = coupled(&model);
    let stages = [Stage::Rate {
        rate: 2e-5,
        duration: 1.0,
    }];
    let driver = Driver {
        stepping: Stepping::Adaptive(STEP),
        checkpoint_every: f64::INFINITY,
    };
    let mut at = driver.start(&stages, cp.flow.time());
    let mut rec = Record {
        stop_after: Some(3),
        ..Record::default()
    };
    let e = driver.run(&mut cp, &stages, &mut at, &mut rec).unwrap_err();
    assert_eq!(e, "stopped after 3 steps");
    assert_eq!(rec.steps.len(), 3);
    assert!(rec.checkpoints.is_empty());
    assert_eq!(cp.flow.time(), rec.steps[2].1);
    let t = cp.flow.time() + 0.1;
    let mut rest = Record::default();
    Driver::advance_to(&mut cp, WellControl::Rate(2e-5), t, &mut rest)
        .unwrap()
        .unwrap();
    assert!(!rest.steps.is_empty());
    assert!(
        (cp.flow.time() - t).abs() < 1e-12,
        "{} against {t}",
        cp.flow.time()
    );
}
