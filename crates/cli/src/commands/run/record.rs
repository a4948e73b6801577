//! The run's time series: one row per accepted step (`timeseries.csv`), and the state
//! the schedule loop carries from step to step, as a checkpoint stores it.

use std::fmt::Write as _;

use blockfrac_case::Case;
use blockfrac_sim::checkpoint::{CheckpointError, Reader, Writer};
use blockfrac_sim::coupling::FractureGeometry;
use blockfrac_sim::driver::Progress;

use crate::commands::xlot_report::Sample;

/// One row of the time series.
#[derive(Clone, Copy, Debug)]
pub(super) struct Row {
    pub time: f64,
    pub stage: usize,
    pub well_pressure: f64,
    pub rate: f64,
    pub injected: f64,
    pub balance_error: f64,
    pub dt: f64,
    pub iterations: usize,
    pub cg: usize,
    pub frac: FractureGeometry,
    /// Volume leaked off into the rock since the start, m3.
    pub leaked: f64,
}

const HEADER: &str = "time_s,stage,well_pressure_Pa,rate_m3_per_s,injected_m3,fracture_joints,\
fracture_area_m2,fracture_volume_m3,max_aperture_m,max_distance_m,angle_to_sigma_h_deg,\
extent_x_m,extent_y_m,extent_z_m,failed_tension,failed_shear,reached_boundary,\
balance_error,dt_s,iterations,cg_iterations,leaked_m3";

pub(super) fn csv(rows: &[Row]) -> String {
    let mut s = String::from(HEADER);
    s.push('\n');
    for r in rows {
        let f = &r.frac;
        let _ = writeln!(
            s,
            "{:?},{},{:?},{:?},{:?},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{},{},{},{:?},{:?},{},{},{:?}",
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
            r.cg,
            r.leaked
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
        w.f64(self.leaked);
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
        let leaked = r.f64(W)?;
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
            leaked,
        })
    }
}

/// What the schedule loop carries from step to step besides the coupled model: all a
/// checkpoint needs to go on as the uninterrupted run would.
pub(super) struct RunState {
    /// Where the schedule stands (stage, its end, the next step).
    pub progress: Progress,
    /// The next output time's index.
    pub next_output: usize,
    /// The times of the VTU pairs written, s.
    pub vtu_times: Vec<f64>,
    /// The time series so far.
    pub rows: Vec<Row>,
    /// Wall-clock time of the whole run and of the schedule before this session, s.
    pub seconds_before: (f64, f64),
}

impl RunState {
    /// Encode the state, with `seconds` (s, whole run and schedule) of this session
    /// added to the wall-clock times before it.
    pub fn encode(&self, w: &mut Writer, seconds: (f64, f64)) {
        self.progress.encode(w);
        w.usize(self.next_output);
        w.f64s(&self.vtu_times);
        w.usize(self.rows.len());
        for r in &self.rows {
            r.encode(w);
        }
        w.f64(self.seconds_before.0 + seconds.0);
        w.f64(self.seconds_before.1 + seconds.1);
    }

    /// Read what [`RunState::encode`] wrote.
    pub fn decode(r: &mut Reader) -> Result<RunState, CheckpointError> {
        let progress = Progress::decode(r)?;
        let next_output = r.usize("next output")?;
        let vtu_times = r.f64s("output times")?;
        let n = r.usize("time series")?;
        let rows = (0..n)
            .map(|_| Row::decode(r))
            .collect::<Result<Vec<_>, _>>()?;
        let seconds_before = (r.f64("run time")?, r.f64("run time")?);
        Ok(RunState {
            progress,
            next_output,
            vtu_times,
            rows,
            seconds_before,
        })
    }
}

/// The output times of a case, s from the start of the schedule.
pub(super) fn output_times(case: &Case) -> Vec<f64> {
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

/// The rows as the report sees them.
pub(super) fn rows_view(rows: &[Row]) -> Vec<Sample> {
    rows.iter()
        .map(|r| Sample {
            time: r.time,
            well_pressure: r.well_pressure,
            rate: r.rate,
            injected: r.injected,
            leaked: r.leaked,
            frac: r.frac,
        })
        .collect()
}
