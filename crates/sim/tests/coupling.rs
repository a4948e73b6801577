//! The coupled XLOT on a small borehole model: breakdown in the impermeable limit
//! against Hubbert-Willis, and the volume balance.

use blockfrac_analytical::wellbore::hubbert_willis;
use blockfrac_mesh::generate::generate;
use blockfrac_sim::coupling::{Coupled, Settings};
use blockfrac_sim::flow::{FlowNetwork, FlowParams, OuterBoundary, WellControl};
use blockfrac_sim::joint::JointParams;
use blockfrac_sim::mech::fracture::FailureSettings;
use std::sync::OnceLock;

use blockfrac_sim::calibration::{calibrate, Calibrated, Settings as CalSettings, Targets};
use blockfrac_sim::mech::{MechInput, Mechanics};
use blockfrac_sim::verification::{mech_input, small_borehole};
use blockfrac_sim::{BlockModel, Well};

const MPA: f64 = 1e6;

/// The small borehole box (1.2 x 1.2 x 0.6 m, 0.2 m hole) with the open hole from 0.15
/// to 0.45 m (cased at both ends, away from the drained top and bottom).
fn model() -> BlockModel {
    let p = small_borehole();
    let mesh = generate(&p).unwrap();
    BlockModel::build(
        &mesh,
        &Well {
            axis: p.axis,
            open_hole: [0.15, 0.45],
        },
    )
    .unwrap()
}

/// sigma_H along x, sigma_h along y, sigma_v 50 MPa, tension-positive.
fn stress(s_hmax: f64) -> [[f64; 3]; 3] {
    [
        [-s_hmax * MPA, 0.0, 0.0],
        [0.0, -30.0 * MPA, 0.0],
        [0.0, 0.0, -50.0 * MPA],
    ]
}

/// The rock (E = 20 GPa, nu = 0.25, T = 5 MPa) calibrated (`calibration::calibrate`,
/// the 3DEC stiffness rule, joint cohesion 25 MPa and 35 deg): the blocks, the joint
/// stiffness and the joint tensile strength T_j the assembly needs.
fn calibrated() -> &'static Calibrated {
    static C: OnceLock<Calibrated> = OnceLock::new();
    C.get_or_init(|| {
        let joint = JointParams::new(1.0, 1.0, 5.0 * MPA, 25.0 * MPA, 35f64.to_radians());
        let targets = Targets {
            youngs_modulus: 20e9,
            poisson_ratio: 0.25,
            tensile_strength: 5.0 * MPA,
        };
        calibrate(targets, &CalSettings::new(0.12, 1, joint)).unwrap()
    })
}

/// The coupled model after excavation at P0 = 20 MPa: the calibrated rock (T = 5 MPa),
/// joint cohesion 25 MPa, 35 deg; a 0.01 m3 wellbore; crack_flow on; outer sides
/// drained.
fn coupled(model: &BlockModel, s_hmax: f64) -> Coupled<'_> {
    let cal = calibrated();
    let input = MechInput {
        elastic: cal.blocks,
        joints: cal.joints(),
        ..mech_input(100.0, stress(s_hmax), 20.0 * MPA)
    };
    let mut m = Mechanics::new(model, &input, &vec![false; model.joints.len()]).unwrap();
    m.excavate(model, 20.0 * MPA).unwrap();
    let params: Vec<JointParams> = (0..model.joints.len())
        .map(|j| {
            let (kn, ks) = input.joints.of(model, j);
            JointParams::new(
                kn,
                ks,
                cal.joint_tensile_strength,
                25.0 * MPA,
                35f64.to_radians(),
            )
        })
        .collect();
    m.set_joint_params(model, params).unwrap();
    let net = FlowNetwork::from_model(model).unwrap();
    let fp = FlowParams {
        viscosity: 1e-3,
        bulk_modulus: 2.2e9,
        pore_pressure: 20.0 * MPA,
        well_volume: 0.01,
        boundary: [OuterBoundary::Drained; 6],
    };
    let settings = Settings {
        failure: FailureSettings {
            break_fraction: 1.0,
            ..FailureSettings::default()
        },
        ..Settings::default()
    };
    Coupled::new(model, m, net, fp, true, settings).unwrap()
}

/// Inject at 0.02 L/s into the 0.01 m3 well (4.4 MPa/s) until the well pressure falls
/// during a step (the fracture takes fluid faster than the pump gives it: breakdown; the
/// isolated joints that break earlier do not stop the rise): the breakdown pressure, and
/// the largest volume-balance error over the steps (relative to the gross injected
/// volume).
fn breakdown(s_hmax: f64) -> (f64, f64) {
    let model = model();
    let mut c = coupled(&model, s_hmax);
    let (mut peak, mut balance): (f64, f64) = (0.0, 0.0);
    for _ in 0..600 {
        let s = c.step(0.05, WellControl::Rate(2e-5)).unwrap();
        let b = s.flow.balance;
        balance = balance.max(b.error().abs() / b.gross_injected);
        peak = peak.max(s.flow.well_pressure);
        if s.flow.well_pressure < peak {
            return (peak, balance);
        }
    }
    panic!("no breakdown below {} MPa", peak / MPA);
}

/// The impermeable limit (crack_flow on, fast injection): the peak well pressure within
/// 5 % of Hubbert-Willis `3 sigma_h - sigma_H - P0 + T` (sigma_h = 30, P0 = 20, T = 5
/// MPa, the rock's T that the calibrated assembly reproduces), and the volume balance to
/// 1e-6 at every step.
fn check(s_hmax: f64) -> bool {
    let (pb, balance) = breakdown(s_hmax);
    let hw = hubbert_willis(s_hmax * MPA, 30.0 * MPA, 20.0 * MPA, 5.0 * MPA).unwrap();
    println!(
        "sigma_H {s_hmax} MPa: breakdown {:.3} MPa, Hubbert-Willis {:.3} MPa ({:+.2} %), balance {balance:.1e}",
        pb / MPA,
        hw / MPA,
        100.0 * (pb / hw - 1.0)
    );
    assert!(balance <= 1e-6, "balance {balance}");
    (pb / hw - 1.0).abs() <= 0.05
}

#[test]
fn breakdown_is_hubbert_willis_sigma_hmax_40() {
    assert!(check(40.0));
}

/// The other stress ratios of the acceptance (minutes each: `--ignored`).
#[test]
#[ignore]
fn breakdown_is_hubbert_willis_sigma_hmax_30_35_45() {
    let ok: Vec<bool> = [30.0, 35.0, 45.0].map(check).to_vec();
    assert!(ok.iter().all(|x| *x), "{ok:?}");
}
