//! Tests of the closed-form references: hand-computed values, limits and identities.

use std::f64::consts::PI;

use blockfrac_analytical::*;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

macro_rules! assert_close {
    ($a:expr, $b:expr, $rel:expr) => {{
        let (a, b) = ($a, $b);
        assert!(
            close(a, b, $rel),
            "{} = {a} != {} = {b} (rel {})",
            stringify!($a),
            stringify!($b),
            $rel
        );
    }};
}

const MPA: f64 = 1e6;

#[test]
fn kirsch_wall_conditions() {
    let (a, sh_max, sh_min, pw) = (0.15, 40.0 * MPA, 30.0 * MPA, 25.0 * MPA);
    for k in 0..16 {
        let th = k as f64 * PI / 8.0;
        let s = kirsch(a, a, th, sh_max, sh_min, pw).unwrap();
        assert_close!(s.rr, pw, 1e-12);
        assert!(s.rt.abs() < 1e-6, "s_rt = {}", s.rt);
    }
}

#[test]
fn kirsch_far_field_limit() {
    let (a, sh_max, sh_min, pw) = (0.15, 40.0 * MPA, 30.0 * MPA, 25.0 * MPA);
    let th = 0.3_f64;
    let s = kirsch(a, 1e5, th, sh_max, sh_min, pw).unwrap();
    // Tensor transformation of diag(sH, sh) to polar axes at theta.
    let rr = sh_max * th.cos().powi(2) + sh_min * th.sin().powi(2);
    let tt = sh_max * th.sin().powi(2) + sh_min * th.cos().powi(2);
    let rt = -(sh_max - sh_min) * th.sin() * th.cos();
    assert_close!(s.rr, rr, 1e-8);
    assert_close!(s.tt, tt, 1e-8);
    assert_close!(s.rt, rt, 1e-8);
}

#[test]
fn kirsch_minimum_wall_hoop() {
    // Paper's case: sH = 40, sh = 30 MPa; with p_w = 20 MPa the wall hoop at theta = 0 is
    // 3*30 - 40 - 20 = 30 MPa (hand computed), and it is the minimum around the wall.
    let (a, sh_max, sh_min, pw) = (0.15, 40.0 * MPA, 30.0 * MPA, 20.0 * MPA);
    let hoop0 = kirsch(a, a, 0.0, sh_max, sh_min, pw).unwrap().tt;
    assert_close!(hoop0, 30.0 * MPA, 1e-12);
    assert_close!(
        kirsch_min_wall_hoop(sh_max, sh_min, pw).unwrap(),
        30.0 * MPA,
        1e-15
    );
    for k in 1..64 {
        let th = k as f64 * PI / 64.0;
        assert!(kirsch(a, a, th, sh_max, sh_min, pw).unwrap().tt >= hoop0);
    }
    // Maximum 3 sH - sh - p_w at theta = 90 deg.
    let hoop90 = kirsch(a, a, PI / 2.0, sh_max, sh_min, pw).unwrap().tt;
    assert_close!(hoop90, (120.0 - 30.0 - 20.0) * MPA, 1e-12);
}

#[test]
fn kirsch_hand_value_inside() {
    // r = 2a, theta = 0, sH = 40, sh = 30, p_w = 20 MPa: rho^2 = 1/4, rho^4 = 1/16.
    // s_rr = 20/4 + 35 (3/4) + 5 (1 - 1 + 3/16) = 5 + 26.25 + 0.9375 = 32.1875 MPa
    // s_tt = -5 + 35 (5/4) - 5 (1 + 3/16) = -5 + 43.75 - 5.9375 = 32.8125 MPa
    let s = kirsch(0.15, 0.30, 0.0, 40.0 * MPA, 30.0 * MPA, 20.0 * MPA).unwrap();
    assert_close!(s.rr, 32.1875 * MPA, 1e-12);
    assert_close!(s.tt, 32.8125 * MPA, 1e-12);
    assert!(s.rt.abs() < 1e-6);
}

#[test]
fn kirsch_rotated_input_equals_rotated_angle() {
    // Principal stresses sH along direction beta from x: the general solution at angle
    // theta must equal the principal one at theta - beta.
    let (a, r, sh_max, sh_min, pw) = (0.15, 0.4, 40.0 * MPA, 30.0 * MPA, 22.0 * MPA);
    for &beta in &[0.0, 0.4, 1.0, -2.2] {
        let (sb, cb) = f64::sin_cos(beta);
        let far = PlaneStress {
            sxx: sh_max * cb * cb + sh_min * sb * sb,
            syy: sh_max * sb * sb + sh_min * cb * cb,
            sxy: (sh_max - sh_min) * sb * cb,
        };
        for k in 0..12 {
            let th = k as f64 * PI / 6.0 + 0.1;
            let g = kirsch_general(a, r, th, far, pw).unwrap();
            let p = kirsch(a, r, th - beta, sh_max, sh_min, pw).unwrap();
            assert_close!(g.rr, p.rr, 1e-12);
            assert_close!(g.tt, p.tt, 1e-12);
            assert!((g.rt - p.rt).abs() < 1e-12 * MPA * 40.0);
        }
    }
}

#[test]
fn kirsch_rejects_bad_input() {
    assert!(kirsch(0.15, 0.1, 0.0, 1.0, 1.0, 0.0).is_err());
    assert!(kirsch(-0.15, 0.2, 0.0, 1.0, 1.0, 0.0).is_err());
    assert!(kirsch(0.15, 0.2, f64::NAN, 1.0, 1.0, 0.0).is_err());
    let e = kirsch(0.15, 0.1, 0.0, 1.0, 1.0, 0.0).unwrap_err();
    assert!(e.to_string().contains("`r`"), "{e}");
    assert!(kirsch_min_wall_hoop(30.0, 40.0, 0.0).is_err());
}

#[test]
fn lame_limits_and_identities() {
    let (a, p) = (0.15, 10.0 * MPA);
    let (rr, tt) = lame_infinite(a, 0.3, p).unwrap();
    assert_close!(rr, 2.5 * MPA, 1e-12);
    assert_close!(tt, -2.5 * MPA, 1e-12);
    assert_close!(lame_infinite(a, a, p).unwrap().0, p, 1e-15);
    // Thick cylinder: boundary conditions, and b -> infinity gives the plate.
    let b = 2.5;
    let (rra, _) = lame_thick_cylinder(a, b, a, p, 3.0 * MPA).unwrap();
    let (rrb, _) = lame_thick_cylinder(a, b, b, p, 3.0 * MPA).unwrap();
    assert_close!(rra, p, 1e-12);
    assert_close!(rrb, 3.0 * MPA, 1e-12);
    let (rr1, tt1) = lame_thick_cylinder(a, 1e4, 0.3, p, 0.0).unwrap();
    assert_close!(rr1, 2.5 * MPA, 1e-6);
    assert_close!(tt1, -2.5 * MPA, 1e-6);
    // The paper's 5 m box around a 0.15 m hole: the wall hoop differs from the infinite
    // plate by 2 a^2/(b^2 - a^2) ~ 0.7 %.
    let (_, tt_box) = lame_thick_cylinder(a, b, a, p, 0.0).unwrap();
    let rel = (tt_box - (-p)) / p;
    assert_close!(rel, -2.0 * a * a / (b * b - a * a), 1e-12);
    // Equal pressures: uniform state.
    let (rr2, tt2) = lame_thick_cylinder(a, b, 1.0, p, p).unwrap();
    assert_close!(rr2, p, 1e-12);
    assert_close!(tt2, p, 1e-12);
    assert!(lame_thick_cylinder(a, 0.1, 0.12, p, 0.0).is_err());
    assert!(lame_thick_cylinder(a, b, 3.0, p, 0.0).is_err());
    assert!(lame_infinite(a, 0.1, p).is_err());
}

#[test]
fn breakdown_pressures_paper_case() {
    // DESIGN section 5: sH = 40, sh = 30, P0 = 20, T = 5 MPa.
    let hw = hubbert_willis(40.0 * MPA, 30.0 * MPA, 20.0 * MPA, 5.0 * MPA).unwrap();
    assert_close!(hw, 35.0 * MPA, 1e-15);
    let hf0 = haimson_fairhurst(40.0 * MPA, 30.0 * MPA, 20.0 * MPA, 5.0 * MPA, 0.0).unwrap();
    assert_close!(hf0, 27.5 * MPA, 1e-15);
    // eta = alpha (1-2nu)/(2(1-nu)) = 1 * 0.5 / 1.5 = 1/3 for nu = 0.25.
    let eta = poroelastic_eta(1.0, 0.25).unwrap();
    assert_close!(eta, 1.0 / 3.0, 1e-15);
    // (90 - 40 + 5 - 2/3*20) / (2 * 2/3) = (55 - 13.333)/1.3333 = 31.25 MPa.
    let hf = haimson_fairhurst(40.0 * MPA, 30.0 * MPA, 20.0 * MPA, 5.0 * MPA, eta).unwrap();
    assert_close!(hf, 31.25 * MPA, 1e-12);
    // Hubbert-Willis equals the Kirsch wall hoop (effective) reaching -T.
    let hoop_eff = kirsch_min_wall_hoop(
        40.0 * MPA - 20.0 * MPA,
        30.0 * MPA - 20.0 * MPA,
        hw - 20.0 * MPA,
    )
    .unwrap();
    assert_close!(hoop_eff, -5.0 * MPA, 1e-12);
    assert!(poroelastic_eta(1.0, 0.5).is_err());
    assert!(poroelastic_eta(1.2, 0.25).is_err());
    assert!(hubbert_willis(30.0, 40.0, 0.0, 1.0).is_err());
    assert!(hubbert_willis(40.0, 30.0, 0.0, -1.0).is_err());
    assert!(haimson_fairhurst(40.0, 30.0, 0.0, 1.0, 0.6).is_err());
}

#[test]
fn moduli_helpers() {
    assert_close!(
        plane_strain_modulus(20e9, 0.25).unwrap(),
        20e9 / 0.9375,
        1e-15
    );
    assert!(plane_strain_modulus(20e9, 0.5).is_err());
    assert!(plane_strain_modulus(20e9, 0.0).is_err());
    assert!(plane_strain_modulus(-1.0, 0.2).is_err());
    assert_close!(k_prime(1e6).unwrap(), 4.0 * (2.0 / PI).sqrt() * 1e6, 1e-15);
    assert_close!(mu_prime(1e-3).unwrap(), 12e-3, 1e-15);
    assert!(mu_prime(0.0).is_err());
}

/// Composite Simpson rule on [a, b] with n (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(a + i as f64 * h);
    }
    s * h / 3.0
}

#[test]
fn sneddon_penny_values_and_volume() {
    let e_p = plane_strain_modulus(20e9, 0.25).unwrap();
    let (big_r, p) = (1.0, 1.0 * MPA);
    // w(0) = 8 p R / (pi E') = 8e6 / (pi 21.333e9) = 1.19366e-4 m.
    let w0 = penny_max_opening(big_r, p, e_p).unwrap();
    assert_close!(w0, 8.0e6 / (PI * 20e9 / 0.9375), 1e-15);
    assert_close!(w0, 1.193_662e-4, 1e-6);
    assert_close!(penny_opening(big_r, p, e_p, 0.6).unwrap(), w0 * 0.8, 1e-12);
    assert_eq!(penny_opening(big_r, p, e_p, 1.0).unwrap(), 0.0);
    // Volume by quadrature in the variable s = sqrt(1 - (r/R)^2) (smooth integrand):
    // r dr = -R^2 s ds, so V = 2 pi R^2 int_0^1 w(s) s ds.
    let v_num = simpson(
        |s| {
            let r = big_r * (1.0 - s * s).sqrt();
            2.0 * PI * big_r * big_r * penny_opening(big_r, p, e_p, r.min(big_r)).unwrap() * s
        },
        0.0,
        1.0,
        200,
    );
    let v = penny_volume(big_r, p, e_p).unwrap();
    assert_close!(v_num, v, 1e-10);
    assert_close!(v, 16.0e6 / (3.0 * e_p), 1e-15);
    assert_close!(
        penny_stress_intensity(big_r, p, e_p).unwrap(),
        2.0e6 / PI.sqrt(),
        1e-15
    );
    assert!(penny_opening(big_r, p, e_p, 1.1).is_err());
    assert!(penny_volume(big_r, p, -1.0).is_err());
}

#[test]
fn griffith_values_and_area() {
    let e_p = 20e9;
    let (c, p) = (0.5, 2.0 * MPA);
    // w(0) = 4 p c / E' = 4 * 2e6 * 0.5 / 20e9 = 2e-4 m.
    assert_close!(griffith_max_opening(c, p, e_p).unwrap(), 2e-4, 1e-15);
    // Area = 2 pi p c^2 / E' = 2 pi 2e6 0.25 / 20e9 = pi/2 * 1e-4 m2.
    let area = griffith_area(c, p, e_p).unwrap();
    assert_close!(area, PI / 2.0 * 1e-4, 1e-14);
    let num = simpson(
        |th: f64| {
            // x = c sin(th), dx = c cos(th) dth: smooth.
            griffith_opening(c, p, e_p, (c * th.sin()).clamp(-c, c)).unwrap() * c * th.cos()
        },
        -PI / 2.0,
        PI / 2.0,
        200,
    );
    assert_close!(num, area, 1e-10);
    assert_close!(
        griffith_stress_intensity(c, p, e_p).unwrap(),
        p * (PI * c).sqrt(),
        1e-15
    );
    assert!(griffith_opening(c, p, e_p, 0.6).is_err());
}

#[test]
fn radial_vertices_scaling() {
    let e_p = plane_strain_modulus(20e9, 0.25).unwrap();
    let mu_p = mu_prime(1e-3).unwrap();
    let k_p = k_prime(1e6).unwrap();
    let q = 5e-4;
    let t = 30.0;
    let m1 = radial_viscosity(e_p, mu_p, q, t).unwrap();
    let m2 = radial_viscosity(e_p, mu_p, q, 2.0 * t).unwrap();
    assert_close!(m2.length / m1.length, 2f64.powf(4.0 / 9.0), 1e-12);
    assert_close!(
        m2.opening_centre / m1.opening_centre,
        2f64.powf(1.0 / 9.0),
        1e-12
    );
    assert!(m1.net_pressure.is_none());
    // Hand value: R = 0.6955 (E' Q^3 t^4 / mu')^(1/9).
    let r_hand = 0.6955 * (e_p * q * q * q * t.powi(4) / mu_p).powf(1.0 / 9.0);
    assert_close!(m1.length, r_hand, 1e-14);
    // Viscosity vertex: volume ~ Q t. With the zero-order opening profile the volume is
    // within a few percent of Q t; check the order of magnitude through w0 R^2.
    let v_est = m1.opening_centre * m1.length * m1.length;
    assert!(
        v_est > 0.5 * q * t && v_est < 3.0 * q * t,
        "{v_est} vs {}",
        q * t
    );

    let k1 = radial_toughness(e_p, k_p, q, t).unwrap();
    let k2 = radial_toughness(e_p, k_p, q, 2.0 * t).unwrap();
    assert_close!(k2.length / k1.length, 2f64.powf(0.4), 1e-12);
    assert_close!(k2.opening_centre / k1.opening_centre, 2f64.powf(0.2), 1e-12);
    assert_close!(
        k2.net_pressure.unwrap() / k1.net_pressure.unwrap(),
        2f64.powf(-0.2),
        1e-12
    );
}

#[test]
fn radial_toughness_is_sneddon_at_k_ic() {
    // The K vertex is a penny crack at uniform net pressure with K_I = K_Ic and V = Q t:
    // checks the three constants against each other to their 4 digits.
    let e_p = plane_strain_modulus(30e9, 0.2).unwrap();
    let k_ic = 1.5e6;
    let k_p = k_prime(k_ic).unwrap();
    let (q, t) = (1e-3, 100.0);
    let k = radial_toughness(e_p, k_p, q, t).unwrap();
    let p = k.net_pressure.unwrap();
    assert_close!(
        penny_stress_intensity(k.length, p, e_p).unwrap(),
        k_ic,
        1e-3
    );
    assert_close!(penny_volume(k.length, p, e_p).unwrap(), q * t, 2e-3);
    assert_close!(
        penny_max_opening(k.length, p, e_p).unwrap(),
        k.opening_centre,
        1e-3
    );
}

#[test]
fn kgd_toughness_is_griffith_at_k_ic() {
    let e_p = plane_strain_modulus(30e9, 0.2).unwrap();
    let k_ic = 1.5e6;
    let k_p = k_prime(k_ic).unwrap();
    let (q, t) = (1e-4, 50.0);
    let k = kgd_toughness(e_p, k_p, q, t).unwrap();
    let p = k.net_pressure.unwrap();
    assert_close!(
        griffith_stress_intensity(k.length, p, e_p).unwrap(),
        k_ic,
        1e-12
    );
    assert_close!(griffith_area(k.length, p, e_p).unwrap(), q * t, 1e-3);
    assert_close!(
        griffith_max_opening(k.length, p, e_p).unwrap(),
        k.opening_centre,
        1e-3
    );
    let k2 = kgd_toughness(e_p, k_p, q, 2.0 * t).unwrap();
    assert_close!(k2.length / k.length, 2f64.powf(2.0 / 3.0), 1e-12);
    assert_close!(
        k2.opening_centre / k.opening_centre,
        2f64.powf(1.0 / 3.0),
        1e-12
    );
}

#[test]
fn kgd_viscosity_scaling_and_volume() {
    let e_p = plane_strain_modulus(20e9, 0.25).unwrap();
    let mu_p = mu_prime(0.1).unwrap();
    let (q, t) = (1e-4, 20.0);
    let m = kgd_viscosity(e_p, mu_p, q, t).unwrap();
    let m2 = kgd_viscosity(e_p, mu_p, q, 2.0 * t).unwrap();
    assert_close!(m2.length / m.length, 2f64.powf(2.0 / 3.0), 1e-12);
    assert_close!(
        m2.opening_centre / m.opening_centre,
        2f64.powf(1.0 / 3.0),
        1e-12
    );
    assert_close!(
        m2.net_pressure.unwrap() / m.net_pressure.unwrap(),
        2f64.powf(-1.0 / 3.0),
        1e-12
    );
    // The M-vertex opening is close to an ellipse with a blunter tip: area between
    // 0.7 and 1.0 of (pi/2) w0 l... it must be about Q t.
    let area_ellipse = PI / 2.0 * m.opening_centre * m.length;
    assert!(
        (area_ellipse / (q * t) - 1.0).abs() < 0.15,
        "{}",
        area_ellipse / (q * t)
    );
}

#[test]
fn regime_time() {
    // t_mk by hand for E' = 1e10, mu' = 1e-2, K' = 1e6, Q = 1e-3:
    // mu'^5 E'^13 Q^3 / K'^18 = 1e-10 * 1e130 * 1e-9 / 1e108 = 1e3, sqrt = 31.62 s.
    let tmk = t_mk(1e10, 1e-2, 1e6, 1e-3).unwrap();
    assert_close!(tmk, 1e3f64.sqrt(), 1e-12);
    assert_eq!(radial_regime(1.0, tmk).unwrap(), RadialRegime::Viscosity);
    assert_eq!(radial_regime(100.0, tmk).unwrap(), RadialRegime::Transition);
    assert_eq!(radial_regime(1e9, tmk).unwrap(), RadialRegime::Toughness);
    assert!(t_mk(1e10, 0.0, 1e6, 1e-3).is_err());
}

#[test]
fn kgd_toughness_number_against_the_vertices() {
    // The two vertices' lengths at the same time differ by a power of K_m only:
    // l_k / l_m = (0.9324 / 0.6152) K_m^(-2/3), from the vertex formulas.
    let e_p = plane_strain_modulus(20e9, 0.25).unwrap();
    let (mu_p, q, t) = (mu_prime(1e-3).unwrap(), 1.6e-6, 10.0);
    for k_p in [1e5, 1e6, 1e7] {
        let km = kgd_toughness_number(e_p, mu_p, k_p, q).unwrap();
        let lm = kgd_viscosity(e_p, mu_p, q, t).unwrap().length;
        let lk = kgd_toughness(e_p, k_p, q, t).unwrap().length;
        assert_close!(lk / lm, 0.9324 / 0.6152 * km.powf(-2.0 / 3.0), 1e-12);
    }
    assert!(kgd_toughness_number(e_p, mu_p, 0.0, q).is_err());
}

#[test]
fn radial_viscosity_pressure_profile() {
    let e_p: f64 = 2e10;
    let mu_p: f64 = 0.012;
    let t: f64 = 10.0;
    let scale = (mu_p * e_p * e_p / t).cbrt();
    // Pi(0.5) = 0.3581 (2.479 - 2/(3 0.5^(1/3))) - 0.09269 (ln 0.25 + 1)
    //         = 0.3581 * 1.639053 + 0.09269 * 0.386294 = 0.586945 + 0.035806 = 0.622751
    let p = radial_viscosity_net_pressure(e_p, mu_p, t, 0.5).unwrap();
    assert_close!(p / scale, 0.622_751, 2e-6);
    // Decreasing along the fracture, negative near the tip.
    let p1 = radial_viscosity_net_pressure(e_p, mu_p, t, 0.1).unwrap();
    let p9 = radial_viscosity_net_pressure(e_p, mu_p, t, 0.999).unwrap();
    assert!(p1 > p && p > p9 && p9 < 0.0);
    assert!(radial_viscosity_net_pressure(e_p, mu_p, t, 0.0).is_err());
}

#[test]
fn radial_joint_flow() {
    // p(r) = p_w - 6 mu Q ln(r/r_w) / (pi a^3):
    // mu = 1e-3, Q = 1e-6, a = 1e-4, r_w = 0.15, r = 1.5:
    // 6e-9 * ln 10 / (pi 1e-12) = 6e3 * 2.302585 / pi = 4397.6 Pa.
    let p = radial_joint_flow_pressure(30e6, 1e-6, 1e-3, 1e-4, 0.15, 1.5).unwrap();
    assert_close!(30e6 - p, 6e3 * 10f64.ln() / PI, 1e-12);
    assert_close!(
        radial_joint_flow_pressure(30e6, 1e-6, 1e-3, 1e-4, 0.15, 0.15).unwrap(),
        30e6,
        1e-15
    );
    // Mass balance: the flux through any circle equals Q (numerical derivative).
    let (r, h) = (0.7, 1e-5);
    let dp = (radial_joint_flow_pressure(30e6, 1e-6, 1e-3, 1e-4, 0.15, r + h).unwrap()
        - radial_joint_flow_pressure(30e6, 1e-6, 1e-3, 1e-4, 0.15, r - h).unwrap())
        / (2.0 * h);
    let flux = -2.0 * PI * r * (1e-4f64).powi(3) / (12.0 * 1e-3) * dp;
    assert_close!(flux, 1e-6, 1e-6);
    assert!(radial_joint_flow_pressure(30e6, 1e-6, 1e-3, 1e-4, 0.15, 0.1).is_err());
}

#[test]
fn wellbore_storage() {
    // 0.5 L/s into 1 m3 of water (2.2 GPa): 1.1 MPa/s.
    assert_close!(
        wellbore_storage_rate(5e-4, 2.2e9, 1.0).unwrap(),
        1.1e6,
        1e-15
    );
    assert!(wellbore_storage_rate(5e-4, 2.2e9, 0.0).is_err());
}
