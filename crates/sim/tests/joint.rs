//! Single-joint driver tests of the joint law (crates/sim/src/joint) against hand-computed
//! values, and every tangent against central differences (STYLE habit 5).

use blockfrac_sim::joint::*;
use blockfrac_sim::testing::{central_difference, check_jacobian};

const MPA: f64 = 1e6;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

macro_rules! assert_close {
    ($a:expr, $b:expr) => {
        assert_close!($a, $b, 1e-12)
    };
    ($a:expr, $b:expr, $tol:expr) => {{
        let (a, b) = ($a, $b);
        assert!(
            close(a, b, $tol),
            "{} = {a:e} != {} = {b:e}",
            stringify!($a),
            stringify!($b)
        );
    }};
}

/// kn = 1e11 Pa/m, ks = 5e10 Pa/m, T = 5 MPa, c = 10 MPa, phi = 35 deg; residual phi_r =
/// 30 deg, T_r = c_r = 0.
fn params() -> JointParams {
    let mut p = JointParams::new(1e11, 5e10, 5.0 * MPA, 10.0 * MPA, 35f64.to_radians());
    p.residual_friction_angle = 30f64.to_radians();
    p.validate().unwrap();
    p
}

/// sigma_n0 = 30 MPa total, p0 = 20 MPa: sigma_n0' = 10 MPa; no initial shear.
fn insitu() -> InSitu {
    InSitu {
        sigma_n0: 30.0 * MPA,
        tau0: [0.0, 0.0],
        p0: 20.0 * MPA,
    }
}

fn kin(du_n: f64, s: f64, t: f64) -> Kinematics {
    Kinematics { du_n, du_s: [s, t] }
}

fn outputs(r: &Response) -> Vec<f64> {
    vec![r.sigma_n, r.tau[0], r.tau[1]]
}

fn flat(m: &[[f64; 3]; 3]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

/// Checks the response's tangent and d/dp against central differences of `update` from
/// the same committed state.
fn check_tangent(params: &JointParams, state: &JointState, ins: &InSitu, k: &Kinematics, p: f64) {
    let r = update(params, state, ins, k, p);
    let f = |x: &[f64]| {
        outputs(&update(
            params,
            state,
            ins,
            &Kinematics::from_array([x[0], x[1], x[2]]),
            p,
        ))
    };
    check_jacobian(f, &k.to_array(), &flat(&r.tangent), 1e-10, 1e-6)
        .unwrap_or_else(|e| panic!("state {:?} at {k:?}: {e}", state));
    let fp = |x: &[f64]| outputs(&update(params, state, ins, k, x[0]));
    let dp: Vec<f64> = r.d_dp.to_vec();
    check_jacobian(fp, &[p], &dp, 1.0, 1e-9).unwrap_or_else(|e| panic!("d/dp: {e}"));
    // The stiffness is the tangent with its first row negated.
    let kst = r.stiffness();
    for (k0, t0) in kst[0].iter().zip(&r.tangent[0]) {
        assert_eq!(*k0, -t0);
    }
}

#[test]
fn intact_elastic_hand_values() {
    let (pa, mut ins) = (params(), insitu());
    ins.tau0 = [2.0 * MPA, -MPA];
    // sigma_n' = 10 MPa - 1e11 * 1e-5 = 9 MPa; sigma_n = 9 + 22 = 31 MPa;
    // tau = (2 MPa + 5e10 * 2e-6, -1 MPa - 5e10 * 1e-6) = (2.1, -1.05) MPa.
    let k = kin(1e-5, 2e-6, -1e-6);
    let r = update(&pa, &JointState::default(), &ins, &k, 22.0 * MPA);
    assert_eq!(r.state.name(), "intact");
    assert_eq!(r.failed_now, None);
    assert_close!(r.sigma_n_eff, 9.0 * MPA);
    assert_close!(r.sigma_n, 31.0 * MPA);
    assert_close!(r.tau[0], 2.1 * MPA);
    assert_close!(r.tau[1], -1.05 * MPA);
    assert_eq!(r.traction_vector(), [-31.0 * MPA, r.tau[0], r.tau[1]]);
    assert_eq!(
        r.stiffness(),
        [[1e11, 0.0, 0.0], [0.0, 5e10, 0.0], [0.0, 0.0, 5e10]]
    );
    // At zero increment and p = p0 the joint carries its in-situ tractions.
    let r0 = update(
        &pa,
        &JointState::default(),
        &ins,
        &kin(0.0, 0.0, 0.0),
        20.0 * MPA,
    );
    assert_close!(r0.sigma_n, 30.0 * MPA);
    assert_eq!(r0.tau, ins.tau0);
    check_tangent(&pa, &JointState::default(), &ins, &k, 22.0 * MPA);
}

#[test]
fn tensile_failure_at_t() {
    let (pa, ins) = (params(), insitu());
    // Fails when sigma_n' = 10 MPa - kn du_n = -T = -5 MPa: du_n = 15e6 / 1e11 = 1.5e-4 m.
    let s0 = JointState::default();
    let below = update(
        &pa,
        &s0,
        &ins,
        &kin(1.5e-4 * (1.0 - 1e-9), 0.0, 0.0),
        20.0 * MPA,
    );
    assert_eq!(below.failed_now, None);
    assert_close!(below.sigma_n_eff, -5.0 * MPA, 1e-8);
    let c = strength_check(
        &pa,
        &IntactHistory::default(),
        &ins,
        &kin(1.4e-4, 0.0, 0.0),
        20.0 * MPA,
    );
    // sigma_n' = -4 MPa: tension excess 4 - 5 = -1 MPa; shear excess 0 - (10 - 4 tan 35).
    assert_close!(c.tension, -MPA, 1e-9);
    assert_close!(
        c.shear,
        -(10.0 - 4.0 * 35f64.to_radians().tan()) * MPA,
        1e-9
    );
    assert_eq!(c.worst(), None);
    let at = update(
        &pa,
        &s0,
        &ins,
        &kin(1.5e-4 * (1.0 + 1e-9), 0.0, 0.0),
        20.0 * MPA,
    );
    assert_eq!(at.failed_now, Some(FailureMode::Tension));
    assert!(matches!(at.state, JointState::Open(_)));
    assert_eq!(at.state.broken().unwrap().mode, FailureMode::Tension);
    // Open: the fluid pressure alone acts on the faces.
    assert_eq!(at.sigma_n, 20.0 * MPA);
    assert_eq!(at.sigma_n_eff, 0.0);
    assert_eq!(at.tau, [0.0, 0.0]);
    assert_eq!(at.tangent, [[0.0; 3]; 3]);
}

#[test]
fn shear_failure_then_residual_slip() {
    let (pa, ins) = (params(), insitu());
    let p = 20.0 * MPA;
    // sigma_n' = 10 MPa: strength c + sigma' tan(phi) = 10 + 10 tan 35 = 17.00208 MPa,
    // reached at du_s = 17.00208e6 / 5e10 = 3.400415e-4 m.
    let strength = 10.0 * MPA + 10.0 * MPA * 35f64.to_radians().tan();
    let us_fail = strength / pa.ks;
    let r = update(
        &pa,
        &JointState::default(),
        &ins,
        &kin(0.0, us_fail * 0.999, 0.0),
        p,
    );
    assert_eq!(r.failed_now, None);
    let k = kin(0.0, us_fail * 1.001, 0.0);
    let c = strength_check(&pa, &IntactHistory::default(), &ins, &k, p);
    assert_close!(c.shear, 0.001 * strength, 1e-9);
    assert_eq!(c.worst().unwrap().0, FailureMode::Shear);
    let r = update(&pa, &JointState::default(), &ins, &k, p);
    assert_eq!(r.failed_now, Some(FailureMode::Shear));
    // Broken: residual |tau| = c_r + sigma' tan(phi_r) = 10 tan 30 = 5.773503 MPa.
    let JointState::Slip(h) = r.state else {
        panic!("expected slip, got {:?}", r.state)
    };
    let tau_r = 10.0 * MPA * 30f64.to_radians().tan();
    assert_close!(r.tau[0], tau_r, 1e-12);
    assert_close!(r.tau[1], 0.0);
    assert_close!(r.sigma_n_eff, 10.0 * MPA);
    assert_close!(h.plastic_slip[0], k.du_s[0] - tau_r / pa.ks, 1e-12);
    assert_close!(h.slip_path, h.plastic_slip[0], 1e-12);
    assert_eq!(h.mode, FailureMode::Shear);
}

#[test]
fn unload_reload_stays_broken_with_residual_strength() {
    let (pa, ins) = (params(), insitu());
    let p = 20.0 * MPA;
    let tau_r = 10.0 * MPA * 30f64.to_radians().tan();
    let k1 = kin(0.0, 4e-4, 0.0);
    let r1 = update(&pa, &JointState::default(), &ins, &k1, p);
    assert_eq!(r1.failed_now, Some(FailureMode::Shear));
    let up = r1.state.broken().unwrap().plastic_slip[0];
    // Unload a little: elastic (stick) with the residual reference.
    let k2 = kin(0.0, 4e-4 - 1e-5, 0.0);
    let r2 = update(&pa, &r1.state, &ins, &k2, p);
    assert!(matches!(r2.state, JointState::Stick(_)));
    assert_close!(r2.tau[0], tau_r - pa.ks * 1e-5, 1e-12);
    // Unload fully: reverse slip at -tau_r.
    let r3 = update(&pa, &r2.state, &ins, &kin(0.0, 0.0, 0.0), p);
    assert!(matches!(r3.state, JointState::Slip(_)));
    assert_close!(r3.tau[0], -tau_r, 1e-12);
    let h3 = r3.state.broken().unwrap();
    // Plastic slip went back by (ks up - tau_r... ): the new reference is tau_r/ks.
    assert_close!(h3.plastic_slip[0], tau_r / pa.ks, 1e-12);
    assert_close!(h3.slip_path, up + (up - tau_r / pa.ks), 1e-12);
    // Reload to the old peak: the intact strength is gone for good.
    let r4 = update(&pa, &r3.state, &ins, &k1, p);
    assert!(r4.state.is_broken());
    assert_close!(r4.tau[0], tau_r, 1e-12);
    assert_eq!(r4.failed_now, None);
    // Tension: the broken joint opens at sigma_n' = 0 (T_r = 0), the intact one held to -T.
    let r5 = update(&pa, &r4.state, &ins, &kin(1.0001e-4, 4e-4, 0.0), p);
    assert!(matches!(r5.state, JointState::Open(_)));
    let r6 = update(&pa, &r4.state, &ins, &kin(0.9999e-4, 4e-4, 0.0), p);
    assert!(!matches!(r6.state, JointState::Open(_)));
}

#[test]
fn closure_open_to_closed_with_kn() {
    let (pa, ins) = (params(), insitu());
    let p = 25.0 * MPA;
    let open = update(&pa, &JointState::default(), &ins, &kin(2e-4, 3e-5, 0.0), p);
    assert!(matches!(open.state, JointState::Open(_)));
    assert_eq!(open.sigma_n, p);
    // Still open just beyond the contact point du_n = sigma_n0'/kn = 1e-4 m.
    let r = update(&pa, &open.state, &ins, &kin(1.2e-4, 3e-5, 0.0), p);
    assert!(matches!(r.state, JointState::Open(_)));
    // Closed: sigma_n' = 10 MPa - 1e11 * 0.6e-4 = 4 MPa; the shear restarts from zero at the
    // shear position where the joint was last open.
    let r = update(&pa, &r.state, &ins, &kin(0.6e-4, 3e-5 + 1e-6, 0.0), p);
    assert!(matches!(r.state, JointState::Stick(_)), "{:?}", r.state);
    assert_close!(r.sigma_n_eff, 4.0 * MPA, 1e-12);
    assert_close!(r.sigma_n, 29.0 * MPA, 1e-12);
    assert_close!(r.tau[0], pa.ks * 1e-6, 1e-9);
    assert_eq!(r.stiffness()[0][0], pa.kn);
}

#[test]
fn slip_coulomb_return_two_dimensional() {
    let (pa, mut ins) = (params(), insitu());
    ins.tau0 = [1.0 * MPA, 0.5 * MPA];
    let p = 20.0 * MPA;
    let state = JointState::Stick(BrokenHistory::fresh(FailureMode::Shear));
    // Trial tau = tau0 + ks du_s = (1 + 5e10 * 1.2e-4, 0.5 + 5e10 * 1.6e-4) MPa = (7, 8.5) MPa;
    // sigma_n' = 10 - 1e11 * 2e-5 = 8 MPa, strength 8 tan 30 = 4.618802 MPa.
    let k = kin(2e-5, 1.2e-4, 1.6e-4);
    let r = update(&pa, &state, &ins, &k, p);
    assert!(matches!(r.state, JointState::Slip(_)));
    let (tx, ty) = (7.0 * MPA, 8.5 * MPA);
    let tn = tx.hypot(ty);
    let strength = 8.0 * MPA * 30f64.to_radians().tan();
    assert_close!(r.tau[0].hypot(r.tau[1]), strength, 1e-12);
    assert_close!(r.tau[0] / r.tau[1], tx / ty, 1e-12);
    assert_close!(r.sigma_n_eff, 8.0 * MPA, 1e-12);
    let h = r.state.broken().unwrap();
    let dl = (tn - strength) / pa.ks;
    assert_close!(h.slip_path, dl, 1e-12);
    assert_close!(h.plastic_slip[0], dl * tx / tn, 1e-12);
    assert_close!(h.plastic_slip[1], dl * ty / tn, 1e-12);
    check_tangent(&pa, &state, &ins, &k, p);
}

/// A dilation angle above the residual friction angle is refused: slipping at
/// `tau = sigma_n' tan(phi_r)` while opening `tan(psi)` per unit slip against `sigma_n'`
/// would create energy (the property tests found a closed cycle returning more work
/// than it took).
#[test]
fn dilation_above_the_residual_friction_is_refused() {
    let mut pa = params();
    pa.dilation_angle = pa.residual_friction_angle;
    pa.validate().unwrap();
    pa.dilation_angle = pa.residual_friction_angle + 1e-3;
    let e = pa.validate().unwrap_err();
    assert!(e.to_string().contains("dilation_angle"), "{e}");
}

#[test]
fn dilation_under_constrained_normal_displacement() {
    let (mut pa, ins) = (params(), insitu());
    pa.dilation_angle = 10f64.to_radians();
    pa.validate().unwrap();
    let p = 20.0 * MPA;
    let state = JointState::Stick(BrokenHistory::fresh(FailureMode::Shear));
    // Trial: sigma' = 10 MPa, tau_tr = 5e10 * 3e-4 = 15 MPa, f = 15 - 10 tan 30 MPa.
    // dl = f / (ks + kn tan(psi) tan(phi_r)); sigma' = 10 MPa + kn tan(psi) dl.
    let k = kin(0.0, 3e-4, 0.0);
    let r = update(&pa, &state, &ins, &k, p);
    let (tpsi, tphi) = (10f64.to_radians().tan(), 30f64.to_radians().tan());
    let f = 15.0 * MPA - 10.0 * MPA * tphi;
    let dl = f / (pa.ks + pa.kn * tpsi * tphi);
    let h = r.state.broken().unwrap();
    assert_close!(h.slip_path, dl, 1e-12);
    assert_close!(h.dilation, tpsi * dl, 1e-12);
    assert_close!(r.sigma_n_eff, 10.0 * MPA + pa.kn * tpsi * dl, 1e-12);
    assert_close!(r.tau[0], r.sigma_n_eff * tphi, 1e-12);
    check_tangent(&pa, &state, &ins, &k, p);
    // Dilation moved the normal spring's reference by tan(psi) dl: with the shear unloaded
    // (du_s = plastic slip, stick) the in-situ effective stress returns at du_n = dilation.
    let r2 = update(
        &pa,
        &r.state,
        &ins,
        &kin(h.dilation, h.plastic_slip[0], 0.0),
        p,
    );
    assert!(matches!(r2.state, JointState::Stick(_)));
    assert_close!(r2.sigma_n_eff, 10.0 * MPA, 1e-9);
    assert!(r2.tau[0].abs() < 1e-3);
    // At the same effective stress the mechanical opening (hence the aperture, unless
    // clamped) is larger by the dilation.
    let u_before = normal_opening(&pa, &ins, &kin(0.0, 0.0, 0.0));
    let u_after = normal_opening(&pa, &ins, &kin(h.dilation, 0.0, 0.0));
    assert_close!(u_after - u_before, h.dilation, 1e-12);

    // Dilation limit reached inside the step: only limit * tan(psi) of opening.
    pa.dilation_limit = 0.5 * dl;
    let r3 = update(&pa, &state, &ins, &k, p);
    let h3 = r3.state.broken().unwrap();
    assert_close!(h3.dilation, tpsi * 0.5 * dl, 1e-12);
    let sig = 10.0 * MPA + pa.kn * tpsi * 0.5 * dl;
    assert_close!(r3.sigma_n_eff, sig, 1e-12);
    assert_close!(r3.tau[0], sig * tphi, 1e-12);
    assert_close!(h3.slip_path, (15.0 * MPA - sig * tphi) / pa.ks, 1e-12);
    check_tangent(&pa, &state, &ins, &k, p);
    // Beyond the limit: no more dilation.
    let r4 = update(&pa, &r3.state, &ins, &kin(0.0, 4e-4, 0.0), p);
    assert_eq!(r4.state.broken().unwrap().dilation, h3.dilation);
}

#[test]
fn effective_stress_fluid_pressure_breaks_under_fixed_total_load() {
    // Stress-controlled driver: the surroundings hold the total normal traction at 30 MPa;
    // equilibrium sigma_n(du_n, p) = 30 MPa gives du_n = (sigma_n0' + p - 30 MPa)/kn.
    // The joint fails in tension when sigma_n' = 30 MPa - p = -T, i.e. p = 35 MPa.
    let (pa, ins) = (params(), insitu());
    let s_app = 30.0 * MPA;
    let solve = |p: f64| kin((ins.sigma_n0_eff() + p - s_app) / pa.kn, 0.0, 0.0);
    let s0 = JointState::default();
    for &p in &[20.0 * MPA, 28.0 * MPA, 34.99 * MPA] {
        let r = update(&pa, &s0, &ins, &solve(p), p);
        assert_eq!(r.failed_now, None, "p = {p}");
        assert_close!(r.sigma_n, s_app, 1e-12);
        assert_close!(r.sigma_n_eff, s_app - p, 1e-9);
    }
    let r = update(&pa, &s0, &ins, &solve(35.01 * MPA), 35.01 * MPA);
    assert_eq!(r.failed_now, Some(FailureMode::Tension));
    // Shear: with tau = 15 MPa held, the strength c + (30 - p) tan(phi) falls below 15 MPa
    // once p > 30 - 5/tan 35 = 22.859 MPa.
    let p_crit = 30.0 * MPA - 5.0 * MPA / 35f64.to_radians().tan();
    let shear = |p: f64| {
        let mut k = solve(p);
        k.du_s = [15.0 * MPA / pa.ks, 0.0];
        update(&pa, &s0, &ins, &k, p)
    };
    assert_eq!(shear(p_crit - 1e3).failed_now, None);
    assert_eq!(shear(p_crit + 1e3).failed_now, Some(FailureMode::Shear));
    // At fixed kinematics the pressure only adds to the total traction (d/dp = [1, 0, 0]).
    let k = kin(1e-5, 1e-5, 0.0);
    let a = update(&pa, &s0, &ins, &k, 20.0 * MPA);
    let b = update(&pa, &s0, &ins, &k, 21.0 * MPA);
    assert_close!(b.sigma_n - a.sigma_n, 1.0 * MPA, 1e-12);
    assert_eq!(a.sigma_n_eff, b.sigma_n_eff);
    assert_eq!(a.d_dp, [1.0, 0.0, 0.0]);
}

fn softening_params() -> JointParams {
    let mut pa = params();
    pa.fracture_energy = Some(500.0); // J/m2 (> T^2/(2 kn) = 125 J/m2)
    pa.validate().unwrap();
    pa
}

#[test]
fn softening_energy_equals_fracture_energy() {
    let (pa, ins) = (softening_params(), insitu());
    let p = 20.0 * MPA;
    let d0 = pa.softening_peak_opening(); // 5e6/1e11 = 5e-5 m
    let dc = pa.softening_final_opening().unwrap(); // 2 G_f / T = 1000/5e6 = 2e-4 m
    assert_close!(d0, 5e-5);
    assert_close!(dc, 2e-4);
    // Monotonic opening from delta = 0 to beyond delta_c; the law is piecewise linear in
    // delta with kinks at d0 and dc, which the grid hits exactly, so the trapezoid rule is
    // exact up to round-off.
    let offset = ins.sigma_n0_eff() / pa.kn; // du_n at delta = 0
    let n1 = 1000;
    let n2 = 4000;
    let mut grid: Vec<f64> = (0..=n1).map(|i| d0 * i as f64 / n1 as f64).collect();
    grid.extend((1..=n2).map(|i| d0 + (dc - d0) * i as f64 / n2 as f64));
    grid.push(dc * 1.1);
    let mut state = JointState::default();
    let mut work = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    let mut broke_at = None;
    for &d in &grid {
        let r = update(&pa, &state, &ins, &kin(offset + d, 0.0, 0.0), p);
        let t = -r.sigma_n_eff; // tensile traction
        if let Some((d_prev, t_prev)) = prev {
            work += 0.5 * (t + t_prev) * (d - d_prev);
        }
        prev = Some((d, t));
        if r.failed_now.is_some() && broke_at.is_none() {
            broke_at = Some(d);
        }
        state = r.state;
    }
    assert!((work - 500.0).abs() <= 1e-6 * 500.0, "work {work} J/m2");
    assert!(broke_at.unwrap() >= dc * (1.0 - 1e-12));
    assert!(matches!(state, JointState::Open(_)));
}

#[test]
fn softening_unloads_to_origin_with_damage() {
    let (pa, ins) = (softening_params(), insitu());
    let p = 20.0 * MPA;
    let off = ins.sigma_n0_eff() / pa.kn;
    let (d0, dc) = (
        pa.softening_peak_opening(),
        pa.softening_final_opening().unwrap(),
    );
    let dm = 0.5 * (d0 + dc);
    let t_dm = pa.tensile_strength * (dc - dm) / (dc - d0); // 2.5 MPa
    let r = update(
        &pa,
        &JointState::default(),
        &ins,
        &kin(off + dm, 0.0, 0.0),
        p,
    );
    assert_close!(-r.sigma_n_eff, t_dm, 1e-12);
    assert_eq!(r.state.name(), "intact");
    // Unload to half the opening: half the traction (secant to the origin).
    let r2 = update(&pa, &r.state, &ins, &kin(off + 0.5 * dm, 0.0, 0.0), p);
    assert_close!(-r2.sigma_n_eff, 0.5 * t_dm, 1e-12);
    // Compression is undamaged: kn.
    let r3 = update(&pa, &r.state, &ins, &kin(off - 1e-5, 0.0, 0.0), p);
    assert_close!(r3.sigma_n_eff, pa.kn * 1e-5, 1e-12);
    // Reload past dm: back on the envelope.
    let d = dm + 0.1 * (dc - dm);
    let r4 = update(&pa, &r2.state, &ins, &kin(off + d, 0.0, 0.0), p);
    assert_close!(
        -r4.sigma_n_eff,
        pa.tensile_strength * (dc - d) / (dc - d0),
        1e-12
    );
    // Tangents on the three branches (away from kinks).
    let s0 = JointState::default();
    check_tangent(&pa, &s0, &ins, &kin(off + 0.5 * d0, 1e-5, 0.0), p);
    check_tangent(&pa, &s0, &ins, &kin(off + dm, 1e-5, 0.0), p);
    check_tangent(&pa, &r.state, &ins, &kin(off + 0.5 * dm, 1e-5, 0.0), p);
    let c = strength_check(
        &pa,
        &IntactHistory::default(),
        &ins,
        &kin(off + dm, 0.0, 0.0),
        p,
    );
    assert!(c.tension < 0.0);
}

#[test]
fn every_tangent_matches_central_differences() {
    let (mut pa, mut ins) = (params(), insitu());
    ins.tau0 = [1.5 * MPA, -0.7 * MPA];
    pa.residual_cohesion = 1.0 * MPA;
    pa.residual_tensile_strength = 0.5 * MPA;
    pa.validate().unwrap();
    let p = 21.0 * MPA;
    let fresh = BrokenHistory::fresh(FailureMode::Shear);
    let used = BrokenHistory {
        plastic_slip: [2e-5, -1e-5],
        slip_path: 3e-5,
        dilation: 1e-6,
        ..fresh
    };
    // (committed state, kinematics, state the law returns there)
    let cases = [
        (JointState::default(), kin(2e-5, 1e-5, -2e-5), "intact"),
        (JointState::Stick(used), kin(2e-5, 3e-5, -1e-5), "stick"),
        (JointState::Slip(used), kin(-1e-5, 2e-4, 1.5e-4), "slip"),
        (JointState::Stick(fresh), kin(3e-5, -2e-4, 1e-4), "slip"),
        (JointState::Open(used), kin(3e-4, 1e-4, 0.0), "open"),
    ];
    for psi in [0.0, 5.0, 20.0] {
        pa.dilation_angle = f64::to_radians(psi);
        for (state, k, name) in &cases {
            assert_eq!(
                update(&pa, state, &ins, k, p).state.name(),
                *name,
                "psi {psi}"
            );
            check_tangent(&pa, state, &ins, k, p);
        }
    }
    // Dilation ending inside the step.
    pa.dilation_limit = used.slip_path + 1e-6;
    check_tangent(&pa, &cases[2].0, &ins, &cases[2].1, p);
    // The aperture derivative.
    let k = kin(2e-4, 0.0, 0.0);
    let a = hydraulic_aperture(&pa, &ins, &k);
    let fd = central_difference(
        |x| vec![hydraulic_aperture(&pa, &ins, &kin(x[0], 0.0, 0.0)).value],
        &[k.du_n],
        1e-9,
    );
    assert_close!(fd[0], a.d_du_n, 1e-6);
    assert_eq!(a.d_du_n, 1.0);
}

#[test]
fn residual_tension_is_lost_once_open() {
    let (mut pa, ins) = (params(), insitu());
    pa.residual_tensile_strength = 1.0 * MPA;
    pa.residual_cohesion = 1.0 * MPA;
    pa.validate().unwrap();
    let p = 20.0 * MPA;
    let s = JointState::Stick(BrokenHistory::fresh(FailureMode::Shear));
    // sigma_n' = 10 - 1e11 * 1.05e-4 = -0.5 MPa: still closed with T_r = 1 MPa.
    let r = update(&pa, &s, &ins, &kin(1.05e-4, 0.0, 0.0), p);
    assert!(matches!(r.state, JointState::Stick(_)));
    assert_close!(r.sigma_n_eff, -0.5 * MPA, 1e-9);
    // Beyond -T_r it opens and loses T_r: at the same kinematics it now stays open.
    let r2 = update(&pa, &s, &ins, &kin(1.2e-4, 0.0, 0.0), p);
    assert!(matches!(r2.state, JointState::Open(_)));
    let r3 = update(&pa, &r2.state, &ins, &kin(1.05e-4, 0.0, 0.0), p);
    assert!(matches!(r3.state, JointState::Open(_)));
}

#[test]
fn hydraulic_aperture_and_fracture_criterion() {
    // kn = 1e12 Pa/m and sigma_n0' = 10 MPa: in-situ closure 10 um = a0, so the in-situ
    // aperture is clamped at a_res.
    let mut pa = params();
    pa.kn = 1e12;
    pa.validate().unwrap();
    let ins = insitu();
    let a = hydraulic_aperture(&pa, &ins, &kin(0.0, 0.0, 0.0));
    assert_eq!(a.value, pa.a_res);
    assert_eq!(a.d_du_n, 0.0);
    // Half the closure: a = a0 + du_n - sigma_n0'/kn = 10 + 5 - 10 = 5 um.
    assert_close!(
        hydraulic_aperture(&pa, &ins, &kin(5e-6, 0.0, 0.0)).value,
        5e-6,
        1e-12
    );
    // Beyond a_max: clamped.
    assert_eq!(
        hydraulic_aperture(&pa, &ins, &kin(1.0, 0.0, 0.0)).value,
        pa.a_max
    );
    // The criterion needs a failed joint with a > a0.
    let k = kin(12e-6, 0.0, 0.0); // a = 12 um > a0
    assert!(!is_hydraulic_fracture(
        &pa,
        &JointState::default(),
        &ins,
        &k
    ));
    let broken = JointState::Open(BrokenHistory::fresh(FailureMode::Tension));
    assert!(is_hydraulic_fracture(&pa, &broken, &ins, &k));
    assert!(!is_hydraulic_fracture(
        &pa,
        &broken,
        &ins,
        &kin(9e-6, 0.0, 0.0)
    ));
    assert_close!(normal_opening(&pa, &ins, &k), 2e-6, 1e-12);
}

#[test]
fn break_joint_and_intact_trial_for_break_and_resolve() {
    let (pa, ins) = (params(), insitu());
    let p = 20.0 * MPA;
    let k = kin(2e-4, 0.0, 0.0); // beyond tensile strength
    let h = IntactHistory::default();
    let trial = intact_trial(&pa, &h, &ins, &k, p);
    assert_eq!(trial.state.name(), "intact");
    assert_close!(trial.sigma_n_eff, -10.0 * MPA, 1e-12);
    let c = strength_check(&pa, &h, &ins, &k, p);
    assert_eq!(c.worst(), Some((FailureMode::Tension, 5.0 * MPA)));
    let b = break_joint(&pa, FailureMode::Tension, &ins, &k, p);
    assert_eq!(b, update(&pa, &JointState::default(), &ins, &k, p));
}

#[test]
fn parameter_validation_names_the_field() {
    let mut pa = params();
    pa.kn = -1.0;
    assert_eq!(pa.validate().unwrap_err().name, "kn");
    let mut pa = params();
    pa.residual_cohesion = 20.0 * MPA;
    assert_eq!(pa.validate().unwrap_err().name, "residual_cohesion");
    let mut pa = params();
    pa.fracture_energy = Some(1e-3);
    let e = pa.validate().unwrap_err();
    assert_eq!(e.name, "fracture_energy");
    assert!(e.to_string().contains("T^2/(2 kn)"), "{e}");
    let mut pa = params();
    pa.a0 = 1e-7;
    assert_eq!(pa.validate().unwrap_err().name, "a0");
    let mut pa = params();
    pa.friction_angle = 2.0;
    assert_eq!(pa.validate().unwrap_err().name, "friction_angle");
}

#[test]
fn jacobian_checker_catches_a_wrong_derivative() {
    let f = |x: &[f64]| vec![x[0] * x[1], x[0].sin()];
    let x = [0.3, 2.0];
    let good = [2.0, 0.3, 0.3f64.cos(), 0.0];
    check_jacobian(f, &x, &good, 1e-6, 1e-8).unwrap();
    let bad = [2.0, 0.3, 0.3f64.cos(), 0.1];
    let e = check_jacobian(f, &x, &bad, 1e-6, 1e-8).unwrap_err();
    assert!(e.contains("(1, 1)"), "{e}");
    assert!(check_jacobian(f, &x, &good[..3], 1e-6, 1e-8).is_err());
}
