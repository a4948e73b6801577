//! Coulomb slip of closed broken joints (`FailureSettings::coulomb_slip`): after the
//! break-and-resolve loop settles, the traction the solved mechanics carries on every
//! closed broken joint lies within its residual Coulomb strength, `|tau| <= c_r +
//! sigma_n' tan(phi_r)`; with the joints stuck (the default) the same solve leaves joints
//! carrying more shear than their friction allows.

use blockfrac_sim::joint::JointState;
use blockfrac_sim::mech::fracture::{FailureSettings, SLIP_TOLERANCE};
use blockfrac_sim::mech::Mechanics;
use blockfrac_sim::testing::{excavated_breakable, model_of, small_borehole};
use blockfrac_sim::BlockModel;

const MPA: f64 = 1e6;

/// The small borehole excavated at P0 with DESIGN's cohesion of 10 MPa: the wall breaks
/// out in shear (UCS 38 MPa against an effective hoop stress of 50 MPa).
fn breakout(model: &BlockModel, coulomb_slip: bool) -> Mechanics {
    let mut m = excavated_breakable(model, 10.0 * MPA).unwrap();
    let settings = FailureSettings {
        coulomb_slip,
        ..FailureSettings::coupled()
    };
    let s = m.solve_with_failure(model, &settings).unwrap();
    assert!(s.broken_shear > 0, "the wall breaks out in shear: {s:?}");
    m
}

/// The largest excess of shear traction over the residual Coulomb strength (Pa) over
/// the closed broken joints, and how many there are.
fn worst_excess(model: &BlockModel, m: &Mechanics) -> (f64, usize) {
    let mut worst = f64::NEG_INFINITY;
    let mut closed = 0;
    for (j, st) in m.joint_states().iter().enumerate() {
        if !matches!(st, JointState::Stick(_) | JointState::Slip(_)) {
            continue;
        }
        closed += 1;
        let t = m.joint_traction(model, j);
        let f = &model.joints[j].frame;
        let tn = t[0] * f.n[0] + t[1] * f.n[1] + t[2] * f.n[2];
        let sigma_eff = -tn - m.joint_pressure[j];
        let shear = [0, 1, 2].map(|a| t[a] - tn * f.n[a]);
        let tau = (shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]).sqrt();
        let prm = &m.joint_params()[j];
        let strength = prm.residual_cohesion + sigma_eff * prm.residual_friction_angle.tan();
        worst = worst.max(tau - strength);
    }
    (worst, closed)
}

#[test]
fn sliding_joints_carry_no_more_shear_than_their_friction() {
    let model = model_of(&small_borehole()).unwrap();
    let stuck = breakout(&model, false);
    let (excess_stuck, n_stuck) = worst_excess(&model, &stuck);
    eprintln!("stick: {n_stuck} closed broken joints, worst excess {excess_stuck:.4e} Pa");
    assert!(
        excess_stuck > 1.0 * MPA,
        "the stuck solve should overload some joint in shear: {excess_stuck:e} Pa"
    );
    let slid = breakout(&model, true);
    let (excess, n) = worst_excess(&model, &slid);
    eprintln!("slip: {n} closed broken joints, worst excess {excess:.4e} Pa");
    assert!(n > 0);
    // The passes stop once no slip traction moves by SLIP_TOLERANCE; the solve's
    // residual adds a little.
    assert!(
        excess <= 5.0 * SLIP_TOLERANCE,
        "a closed broken joint carries {excess:e} Pa of shear over its friction"
    );
}
