//! The injection schedule and the adaptive time step.

use super::params::{StepReport, WellControl};
use super::solver::FlowSolver;
use super::FlowError;

/// One stage of the injection schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stage {
    /// A constant injection rate.
    Rate {
        /// m3/s: positive injects, 0 shuts in, negative flows back.
        rate: f64,
        /// s (>= 0).
        duration: f64,
    },
    /// A prescribed well pressure.
    Pressure {
        /// Pa, compression-positive.
        pressure: f64,
        /// s (>= 0).
        duration: f64,
    },
}

impl Stage {
    /// Its duration, s.
    pub fn duration(&self) -> f64 {
        match *self {
            Stage::Rate { duration, .. } | Stage::Pressure { duration, .. } => duration,
        }
    }

    /// The well control it applies.
    pub fn control(&self) -> WellControl {
        match *self {
            Stage::Rate { rate, .. } => WellControl::Rate(rate),
            Stage::Pressure { pressure, .. } => WellControl::Pressure(pressure),
        }
    }
}

/// The adaptive time step: after each step `dt <- dt * clamp(dp_target / dp, 1/2, 2)`
/// within `[dt_min, dt_max]`, `dp` the step's largest pressure change (of the well in a
/// rate stage, and of the knots not tied to it). Backward Euler is unconditionally
/// stable, so the step is bounded by accuracy only. A stage's last step ends exactly at
/// the stage's end. `dt_min = dt_max` gives a fixed step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStepping {
    /// First step of each stage, s (> 0).
    pub dt_initial: f64,
    /// Smallest step, s (> 0).
    pub dt_min: f64,
    /// Largest step, s (>= `dt_min`).
    pub dt_max: f64,
    /// Target pressure change per step, Pa (> 0; e.g. 0.1 MPa).
    pub dp_target: f64,
}

/// Totals of a [`run_schedule`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSummary {
    /// Steps taken.
    pub steps: usize,
    /// Largest relative volume-balance error over the steps
    /// ([`super::Balance::relative_error`]).
    pub max_balance_error: f64,
    /// Smallest and largest ratio of `dt` to the explicit limit over the steps.
    pub explicit_ratio: [f64; 2],
}

/// Run `stages` in order on `solver`, calling `on_step` after every step.
pub fn run_schedule(
    solver: &mut FlowSolver,
    stages: &[Stage],
    stepping: &TimeStepping,
    mut on_step: impl FnMut(&StepReport),
) -> Result<RunSummary, FlowError> {
    let ts = stepping;
    for (name, v) in [
        ("dt_initial", ts.dt_initial),
        ("dt_min", ts.dt_min),
        ("dt_max", ts.dt_max),
        ("dp_target", ts.dp_target),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(FlowError::Parameter {
                name,
                value: v,
                reason: "must be finite and > 0",
            });
        }
    }
    if ts.dt_max < ts.dt_min {
        return Err(FlowError::Parameter {
            name: "dt_max",
            value: ts.dt_max,
            reason: "must be >= dt_min",
        });
    }
    for s in stages {
        let d = s.duration();
        if !(d.is_finite() && d >= 0.0) {
            return Err(FlowError::Parameter {
                name: "stage duration",
                value: d,
                reason: "must be finite and >= 0",
            });
        }
    }
    let mut summary = RunSummary {
        steps: 0,
        max_balance_error: 0.0,
        explicit_ratio: [f64::INFINITY, 0.0],
    };
    for stage in stages {
        let end = solver.time() + stage.duration();
        let rate_stage = matches!(stage, Stage::Rate { .. });
        let mut dt = ts.dt_initial.clamp(ts.dt_min, ts.dt_max);
        loop {
            let left = end - solver.time();
            if left <= 1e-12 * end.abs().max(1.0) {
                break;
            }
            // Take what is left if it is within 1 % of a step: no slivers.
            let h = if left <= 1.01 * dt { left } else { dt };
            let w0 = solver.well_pressure();
            let r = solver.step(h, stage.control())?;
            summary.steps += 1;
            summary.max_balance_error = summary.max_balance_error.max(r.balance.relative_error());
            summary.explicit_ratio[0] = summary.explicit_ratio[0].min(r.explicit_ratio);
            summary.explicit_ratio[1] = summary.explicit_ratio[1].max(r.explicit_ratio);
            on_step(&r);
            let mut dp = r.max_knot_change;
            if rate_stage {
                dp = dp.max((r.well_pressure - w0).abs());
            }
            let f = if dp > 0.0 {
                (ts.dp_target / dp).clamp(0.5, 2.0)
            } else {
                2.0
            };
            dt = (dt * f).clamp(ts.dt_min, ts.dt_max);
        }
    }
    Ok(summary)
}
