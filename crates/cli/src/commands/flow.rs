//! `blockfrac run --flow-only [CASE]`: the injection schedule through the joint network
//! with apertures fixed at their in-situ values (no mechanics), for verification and for
//! users who want flow in a fixed fracture network.
//!
//! Each joint's aperture is its hydraulic aperture under the in-situ stress,
//! `clamp(a0 - sigma_n0'/kn, a_res, a_max)` with `sigma_n0' = -n.sigma_0.n - P0`; which
//! joints conduct follows `joints.crack_flow` (on: only broken joints, so none here and
//! the well stores alone; off: every joint). No joint is a fracture, so nothing leaks
//! off (`leaked_m3`, the balance's last term, stays 0). Time stepping: backward Euler,
//! first step 0.01 s, steps between 1e-6 s and 5 s, aiming at 0.1 MPa of well-pressure
//! change.

use std::fmt::Write as _;
use std::path::Path;

use blockfrac_sim::flow::{conducting, run_schedule, FlowNetwork, FlowSolver, TimeStepping};
use blockfrac_sim::joint::{hydraulic_aperture, InSitu, Kinematics};

use super::{build_model, load_case, run_folder, CliError, Console};

/// Run the schedule on the fixed-aperture network; write `timeseries.csv`.
pub fn run(
    case: Option<&Path>,
    out_dir: Option<&Path>,
    force: bool,
    out: &Console,
) -> Result<(), CliError> {
    let c = load_case(case)?;
    let dir = run_folder(case, out_dir, force)?;
    let m = build_model(&c)?;
    let model = &m.blocks;
    let fail = |e: blockfrac_sim::flow::FlowError| CliError::Failed(e.to_string());
    let net = FlowNetwork::from_model(model).map_err(fail)?;
    let j = &c.joints;
    let props = super::calibrate::properties(&c, out)?;
    let s0 = c.stress_tensor();
    let p0 = c.stress.pore_pressure;
    let apertures: Vec<f64> = net
        .element_joint
        .iter()
        .map(|jid| {
            let n = model.joints[jid.idx()].frame.n;
            let (kn, ks) = props.joints.of(model, jid.idx());
            let sn = -(0..3)
                .map(|a| (0..3).map(|b| n[a] * s0[a][b] * n[b]).sum::<f64>())
                .sum::<f64>();
            let prm = super::joint_law(&c, kn, ks, props.tensile_strength);
            let insitu = InSitu {
                sigma_n0: sn,
                tau0: [0.0; 2],
                p0,
            };
            let kin = Kinematics {
                du_n: 0.0,
                du_s: [0.0; 2],
            };
            hydraulic_aperture(&prm, &insitu, &kin).value
        })
        .collect();
    let conducts = conducting(j.crack_flow, &vec![false; apertures.len()]);
    let params = super::flow_params(&c);
    let mut solver = FlowSolver::new(net, params, &apertures, &conducts).map_err(fail)?;
    let stages = super::stages(&c);
    let stepping = TimeStepping {
        dt_initial: 0.01,
        dt_min: 1e-6,
        dt_max: 5.0,
        dp_target: 0.1e6,
    };
    let mut csv = String::from(
        "time_s,dt_s,well_pressure_Pa,rate_m3_per_s,injected_m3,stored_well_m3,stored_joints_m3,drained_m3,balance_error,leaked_m3\n",
    );
    let summary = run_schedule(&mut solver, &stages, &stepping, |r| {
        let b = &r.balance;
        let _ = writeln!(
            csv,
            "{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            r.time,
            r.dt,
            r.well_pressure,
            r.rate,
            b.injected,
            b.well,
            b.joints,
            b.drained,
            b.relative_error(),
            b.leaked
        );
    })
    .map_err(fail)?;
    super::write_text(&dir.join("timeseries.csv"), &csv)?;
    super::write_text(
        &dir.join("status.txt"),
        "complete: flow only (apertures fixed at their in-situ values, no mechanics)\n",
    )?;
    let conducting_joints = conducts.iter().filter(|c| **c).count();
    out.say(format!(
        "flow only: {} of {} joints conduct (crack_flow {}); {} steps; final well pressure {:.3} MPa; largest volume-balance error {:.1e}; dt / explicit limit {:.1e} to {:.1e}",
        conducting_joints,
        conducts.len(),
        if j.crack_flow { "on" } else { "off" },
        summary.steps,
        solver.well_pressure() / 1e6,
        summary.max_balance_error,
        summary.explicit_ratio[0],
        summary.explicit_ratio[1]
    ));
    out.say(format!(
        "wrote {}/timeseries.csv, status.txt",
        dir.display()
    ));
    Ok(())
}
