//! Break-and-resolve: a pressurised wellbore breaks down in tension at the Hubbert-Willis
//! pressure, at the wall along sigma_H, and not below it.

use blockfrac_analytical::wellbore::hubbert_willis;
use blockfrac_mesh::generate::BoreholeBox;
use blockfrac_sim::mech::fracture::FailureSettings;
use blockfrac_sim::mech::Mechanics;
use blockfrac_sim::testing::{excavated_breakable, model_of, small_borehole};
use blockfrac_sim::BlockModel;

const MPA: f64 = 1e6;

fn model() -> (BoreholeBox, BlockModel) {
    let p = small_borehole();
    let m = model_of(&p).unwrap();
    (p, m)
}

/// Mechanics after excavation at P0 with breakable joints (T = 5, c = 25 MPa, 35 deg).
/// The cohesion is high enough that the wall does not break out in shear (UCS 96 MPa
/// against an effective hoop stress of 50 MPa at sigma_h): with 10 MPa (UCS 38 MPa) one
/// sub-contact at the wall fails in shear already at P0, since joints fail per
/// sub-contact (`Mechanics::worst_contact`). These tests are about tensile breakdown.
fn excavated(model: &BlockModel) -> Mechanics {
    excavated_breakable(model, 25.0 * MPA).unwrap()
}

fn broken(m: &Mechanics) -> Vec<usize> {
    m.joint_states()
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_broken())
        .map(|(j, _)| j)
        .collect()
}

/// Nothing breaks at P0; at 0.9 of Hubbert-Willis only isolated cracks start at the wall
/// (a few joints whose wall sub-contact sees the stress concentration of the irregular
/// blocks), which do not grow: the breakdown itself, the unstable growth, comes at the
/// Hubbert-Willis pressure (`tests/coupling.rs`).
#[test]
fn below_the_breakdown_pressure_only_isolated_wall_cracks() {
    let (p, model) = model();
    let pb = hubbert_willis(40.0 * MPA, 30.0 * MPA, 20.0 * MPA, 5.0 * MPA).unwrap();
    let mut m = excavated(&model);
    let settings = FailureSettings::default();
    let s = m.solve_with_failure(&model, &settings).unwrap();
    assert_eq!(s.broken_tension + s.broken_shear, 0, "at P0: {s:?}");
    m.excavate(&model, 0.9 * pb).unwrap();
    let s = m.solve_with_failure(&model, &settings).unwrap();
    let b = broken(&m);
    assert!(b.len() <= 20, "at 0.9 Pb: {s:?}");
    for &j in &b {
        let c = model.joints[j].centroid;
        let r = c[0].hypot(c[1]);
        assert!(r < 1.5 * p.radius, "a crack at r = {r} m at 0.9 Pb");
    }
}

#[test]
fn above_the_breakdown_pressure_the_wall_breaks_along_sigma_h_max() {
    let (p, model) = model();
    let pb = hubbert_willis(40.0 * MPA, 30.0 * MPA, 20.0 * MPA, 5.0 * MPA).unwrap();
    let mut m = excavated(&model);
    m.excavate(&model, 1.05 * pb).unwrap();
    let s = m
        .solve_with_failure(&model, &FailureSettings::default())
        .unwrap();
    let b = broken(&m);
    eprintln!("{s:?}, {} broken", b.len());
    assert!(s.broken_tension > 0, "{s:?}");
    // Near the wall, along sigma_H (x); the joints broken in tension open across y.
    let (mut ny, mut nx) = (0.0, 0.0);
    for &j in &b {
        let jt = &model.joints[j];
        let c = jt.centroid;
        let r = c[0].hypot(c[1]);
        assert!(r < 2.5 * p.radius, "broken joint at r = {r}");
        let off_axis = (c[1] / r).abs();
        assert!(
            off_axis < 0.5,
            "broken joint at {:.0} deg from sigma_H",
            off_axis.asin().to_degrees()
        );
        if let Some(h) = m.joint_states()[j].broken() {
            if h.mode == blockfrac_sim::joint::FailureMode::Tension {
                ny += jt.area * jt.frame.n[1].abs();
                nx += jt.area * jt.frame.n[0].abs();
            }
        }
    }
    assert!(
        ny > 2.0 * nx,
        "broken joints open across sigma_h: |n_y| {ny}, |n_x| {nx}"
    );
}
