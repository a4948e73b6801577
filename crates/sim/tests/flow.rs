//! Flow acceptance tests (issue 5): steady radial flow, transient radial diffusion,
//! wellbore storage, the volume balance and the time-step independence. Each compares
//! with an independent reference and states its tolerance.

use blockfrac_analytical::flow::{radial_joint_flow_pressure, wellbore_storage_rate};
use blockfrac_mesh::generate::generate;
use blockfrac_sim::flow::{
    conducting, run_schedule, FlowNetwork, FlowParams, FlowSolver, OuterBoundary, Stage,
    TimeStepping, WellControl,
};
use blockfrac_sim::testing::small_borehole;
use blockfrac_sim::{BlockModel, Well};

const MU: f64 = 1e-3;
const KF: f64 = 2.2e9;
const P0: f64 = 20e6;

/// A planar disc `r_w <= r <= r_out` in the plane z = 0: `rings + 1` rings at radii
/// `r_w g^j`, `m` knots per ring, quads split along alternating diagonals. Ring 0 is
/// tied to the well; the rim is outer side 0. Returns the network and each knot's radius.
fn disc(r_w: f64, r_out: f64, g: f64, m: usize) -> (FlowNetwork, Vec<f64>) {
    let rings = ((r_out / r_w).ln() / g.ln()).ceil() as usize;
    let g = (r_out / r_w).powf(1.0 / rings as f64);
    let mut pts = Vec::new();
    let mut well = Vec::new();
    let mut side = Vec::new();
    for j in 0..=rings {
        let r = r_w * g.powi(j as i32);
        for i in 0..m {
            let th = 2.0 * std::f64::consts::PI * (i as f64 + 0.5 * (j % 2) as f64) / m as f64;
            pts.push([r * th.cos(), r * th.sin(), 0.0]);
            well.push(j == 0);
            side.push(if j == rings { 1u8 } else { 0 });
        }
    }
    let id = |j: usize, i: usize| (j * m + i % m) as u32;
    let mut tris = Vec::new();
    for j in 0..rings {
        for i in 0..m {
            // Staggered rings: ring j+1 is shifted by half a segment when j is even.
            if j % 2 == 0 {
                tris.push([id(j, i), id(j, i + 1), id(j + 1, i)]);
                tris.push([id(j, i + 1), id(j + 1, i + 1), id(j + 1, i)]);
            } else {
                tris.push([id(j, i), id(j + 1, i + 1), id(j + 1, i)]);
                tris.push([id(j, i), id(j, i + 1), id(j + 1, i + 1)]);
            }
        }
    }
    let net = FlowNetwork::from_triangles(&pts, &tris, &well, &side).expect("disc");
    let radius = net
        .knot_positions
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .collect();
    (net, radius)
}

fn params(boundary: OuterBoundary, well_volume: f64) -> FlowParams {
    FlowParams {
        viscosity: MU,
        bulk_modulus: KF,
        pore_pressure: P0,
        well_volume,
        boundary: [
            boundary,
            OuterBoundary::NoFlow,
            OuterBoundary::NoFlow,
            OuterBoundary::NoFlow,
            OuterBoundary::NoFlow,
            OuterBoundary::NoFlow,
        ],
        leak_off_coefficient: 0.0,
    }
}

/// Steady radial flow (DESIGN section 4; Witherspoon et al. 1980): a disc of uniform
/// aperture, the well at the centre at a prescribed pressure, the rim drained. Tolerance:
/// 1 % of the pressure drop `p_w - P0` at every knot at least 2 edge lengths from the
/// well; the injection rate within 1 % of `pi a^3 dp / (6 mu ln(R/r_w))`.
#[test]
fn steady_radial_flow_matches_log_solution() {
    let (r_w, r_out, a, dp) = (0.1, 5.0, 50e-6, 1e6);
    let (net, radius) = disc(r_w, r_out, 1.08, 64);
    let h = r_w * 0.08;
    let ne = net.element_count();
    let mut s = FlowSolver::new(
        net,
        params(OuterBoundary::Drained, 0.01),
        &vec![a; ne],
        &vec![true; ne],
    )
    .unwrap();
    let mut rate = 0.0;
    for _ in 0..3 {
        rate = s.step(1e6, WellControl::Pressure(P0 + dp)).unwrap().rate;
    }
    let q = std::f64::consts::PI * a.powi(3) * dp / (6.0 * MU * (r_out / r_w).ln());
    let mut worst: f64 = 0.0;
    for (k, &r) in radius.iter().enumerate() {
        if r - r_w >= 2.0 * h {
            let p_ref = radial_joint_flow_pressure(P0 + dp, q, MU, a, r_w, r).unwrap();
            worst = worst.max((s.knot_pressure(k) - p_ref).abs() / dp);
        }
    }
    println!("steady radial: max |p - p_ref| / dp = {worst:.2e}; Q = {rate:.6e} vs {q:.6e} m3/s ({:.2e})", rate / q - 1.0);
    assert!(worst < 0.01, "steady radial error {worst}");
    assert!((rate / q - 1.0).abs() < 0.01);
}

/// Modified Bessel function `e^x K0(x)`, x > 0, from `K0(x) = int_0^inf exp(-x cosh t) dt`
/// (Abramowitz & Stegun 1964, 9.6.24) by the trapezoidal rule (exponentially convergent
/// for this integrand; step 0.02, cut where the integrand is below e^-50).
fn k0_scaled(x: f64) -> f64 {
    let h = 0.02;
    let mut sum = 0.5;
    let mut t: f64 = h;
    loop {
        let v = (-x * (t.cosh() - 1.0)).exp();
        sum += v;
        if v < 1e-22 {
            break;
        }
        t += h;
    }
    sum * h
}

/// Stehfest (1970) inversion of `f(s)` at `t`, `n` even.
fn stehfest(f: impl Fn(f64) -> f64, t: f64, n: usize) -> f64 {
    let fact = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
    let h = n / 2;
    let ln2 = std::f64::consts::LN_2;
    let mut sum = 0.0;
    for i in 1..=n {
        let mut v = 0.0;
        for k in i.div_ceil(2)..=i.min(h) {
            v += (k as f64).powi(h as i32) * fact(2 * k)
                / (fact(h - k) * fact(k) * fact(k - 1) * fact(i - k) * fact(2 * k - i));
        }
        let sign = if (i + h) & 1 == 0 { 1.0 } else { -1.0 };
        sum += sign * v * f(i as f64 * ln2 / t);
    }
    sum * ln2 / t
}

/// Constant-pressure radial diffusion from a well of radius `r_w` into an infinite disc
/// (van Everdingen & Hurst 1949; Carslaw & Jaeger 1959, 13.6): in Laplace space
/// `p_D(r_D, s) = K0(r_D sqrt s) / (s K0(sqrt s))`, inverted with Stehfest (N = 14).
fn radial_constant_pressure(r_d: f64, t_d: f64) -> f64 {
    stehfest(
        |s| {
            let (x0, x1) = (s.sqrt(), r_d * s.sqrt());
            (-(x1 - x0)).exp() * k0_scaled(x1) / (s * k0_scaled(x0))
        },
        t_d,
        14,
    )
}

#[test]
fn stehfest_reference_checks() {
    // Inverse of 1/s^2 is t; of 1/(s+1) is e^-t.
    assert!((stehfest(|s| 1.0 / (s * s), 2.0, 14) - 2.0).abs() < 1e-6);
    assert!((stehfest(|s| 1.0 / (s + 1.0), 1.0, 14) - (-1.0f64).exp()).abs() < 1e-4);
    // K0(1) = 0.4210244382, K0(3) = 0.0347395044 (A&S table 9.8).
    assert!((k0_scaled(1.0) * (-1.0f64).exp() - 0.4210244382).abs() < 1e-9);
    assert!((k0_scaled(3.0) * (-3.0f64).exp() - 0.0347395044).abs() < 1e-10);
    // The radial reference against mpmath 1.3 `invertlaplace(..., method='talbot')` at
    // 30 digits (independent inversion and Bessel function), to 1e-4.
    let talbot = [
        (2.0, [0.631291669028, 0.760540400123, 0.826048242402]),
        (4.0, [0.283769852523, 0.522129489647, 0.652154350583]),
        (8.0, [0.0469499813504, 0.291087860189, 0.47867967125]),
    ];
    for (r_d, want) in talbot {
        for (t_d, w) in [10.0, 100.0, 1000.0].into_iter().zip(want) {
            let got = radial_constant_pressure(r_d, t_d);
            assert!((got - w).abs() < 1e-4, "r_D {r_d} t_D {t_d}: {got} vs {w}");
        }
    }
}

/// Transient: constant-pressure injection into a disc of uniform aperture, against the
/// van Everdingen & Hurst (1949) radial solution (diffusivity `D = a^2 K_f / (12 mu)`).
/// Tolerance: 3 % of the pressure rise `p - P0` at r = 2, 4 and 8 r_w, at
/// t_D = D t / r_w^2 = 10, 100 and 1000 (where `p_D >= 0.05`). The disc reaches 300 r_w,
/// where the pressure stays below 1e-6 of `dp` up to t_D = 1000 (infinite-disc reference).
#[test]
fn transient_radial_diffusion_matches_van_everdingen_hurst() {
    let (r_w, a, dp) = (0.1, 10e-6, 1e6);
    let (net, radius) = disc(r_w, 300.0 * r_w, 1.06, 64);
    let diff = a * a * KF / (12.0 * MU);
    let ne = net.element_count();
    let mut s = FlowSolver::new(
        net,
        params(OuterBoundary::Drained, 1e-12),
        &vec![a; ne],
        &vec![true; ne],
    )
    .unwrap();
    let mut t_prev = 0.0;
    let mut worst: f64 = 0.0;
    for t_d in [10.0, 100.0, 1000.0] {
        let t = t_d * r_w * r_w / diff;
        let stepping = TimeStepping {
            dt_initial: if t_prev == 0.0 { 1e-4 * t } else { 1e-3 * t },
            dt_min: 1e-8 * t,
            dt_max: 0.01 * t,
            dp_target: 0.002 * dp,
        };
        let stage = Stage::Pressure {
            pressure: P0 + dp,
            duration: t - t_prev,
        };
        run_schedule(&mut s, &[stage], &stepping, |_| {}).unwrap();
        t_prev = t;
        for r_d in [2.0, 4.0, 8.0] {
            // The ring nearest r_d r_w, averaged around the ring.
            let r_near = radius
                .iter()
                .copied()
                .min_by(|x, y| (x - r_d * r_w).abs().total_cmp(&(y - r_d * r_w).abs()))
                .unwrap();
            let ring: Vec<usize> = (0..radius.len())
                .filter(|&k| (radius[k] - r_near).abs() < 1e-9)
                .collect();
            let p = ring.iter().map(|&k| s.knot_pressure(k) - P0).sum::<f64>() / ring.len() as f64;
            let p_ref = radial_constant_pressure(r_near / r_w, t_d) * dp;
            let err = (p - p_ref).abs() / p_ref;
            println!(
                "t_D {t_d:6}: r/r_w {:.3}: p_D = {:.5} vs {:.5} ({err:.2e})",
                r_near / r_w,
                p / dp,
                p_ref / dp
            );
            if p_ref >= 0.05 * dp {
                worst = worst.max(err);
            }
        }
    }
    assert!(worst < 0.03, "transient radial error {worst}");
}

/// Wellbore storage before any leak-off (DESIGN section 4): with no conducting joint
/// (crack_flow on, every joint intact) `dp_w/dt = Q K_f / V_w` to 1e-9 relative at every
/// step (steps of 0.01 to 1 s); a shut-in then holds the pressure exactly.
#[test]
fn wellbore_storage_and_shut_in() {
    let (net, _) = disc(0.1, 1.0, 1.2, 16);
    let ne = net.element_count();
    let (q, v_w) = (2e-5, 0.05);
    let mut s = FlowSolver::new(
        net,
        params(OuterBoundary::Drained, v_w),
        &vec![10e-6; ne],
        &conducting(true, &vec![false; ne]),
    )
    .unwrap();
    let rate = wellbore_storage_rate(q, KF, v_w).unwrap();
    let mut p_prev = s.well_pressure();
    let mut worst: f64 = 0.0;
    for dt in [0.01, 0.1, 1.0, 0.3, 0.05] {
        let r = s.step(dt, WellControl::Rate(q)).unwrap();
        let got = (r.well_pressure - p_prev) / dt;
        worst = worst.max((got / rate - 1.0).abs());
        assert!(r.balance.relative_error() <= 1e-9);
        p_prev = r.well_pressure;
    }
    println!("wellbore storage: max |dp/dt / (Q K_f/V_w) - 1| = {worst:.2e}");
    assert!(worst <= 1e-9);
    for dt in [0.5, 5.0, 50.0] {
        let r = s.step(dt, WellControl::Rate(0.0)).unwrap();
        assert_eq!(
            r.well_pressure, p_prev,
            "shut-in must hold the pressure exactly"
        );
    }
}

/// The well pressure's rise over one second (Pa/s) of a closed network injected at `q`
/// (m3/s) once its pressure has equalised (after 20 s), and that step's volume balance
/// error.
fn equalised_rise(s: &mut FlowSolver, q: f64) -> (f64, f64) {
    let mut last = None;
    for _ in 0..20 {
        last = Some(s.step(1.0, WellControl::Rate(q)).unwrap());
    }
    let p1 = last.unwrap().well_pressure;
    let r = s.step(1.0, WellControl::Rate(q)).unwrap();
    (r.well_pressure - p1, r.balance.relative_error())
}

/// A closed network (every side no-flow) under constant rate: once the pressure has
/// equalised, `dp/dt = Q K_f / (V_w + V_joints)` (the whole fluid volume is the store).
#[test]
fn closed_network_stores_everything() {
    let (net, _) = disc(0.1, 1.0, 1.2, 16);
    let v_j: f64 = net.areas.iter().sum::<f64>() * 10e-6;
    let (q, v_w) = (2e-6, 1e-4);
    let ne = net.element_count();
    let mut s = FlowSolver::new(
        net,
        params(OuterBoundary::NoFlow, v_w),
        &vec![10e-6; ne],
        &vec![true; ne],
    )
    .unwrap();
    let (got, balance) = equalised_rise(&mut s, q);
    let want = q * KF / (v_w + v_j);
    println!("closed network: dp/dt = {got:.6e} vs {want:.6e} Pa/s");
    assert!((got / want - 1.0).abs() < 1e-6);
    assert!(balance <= 1e-9);
}

/// Storage apart from conductance ([`FlowSolver::set_apertures_at_knots`]): the closed
/// network of `closed_network_stores_everything`, conducting at 10 um, stores at each
/// element's knot an aperture that grows with the knot's radius (5 um + 10 um per m),
/// as a joint partly open does. Once the pressure has equalised, `dp/dt = Q K_f / (V_w +
/// sum_e sum_c A_e a_ec / 3)`, the knots' apertures and not the conducting ones, to 1e-6.
#[test]
fn storage_at_knots_is_the_pore_volume() {
    let (net, radius) = disc(0.1, 1.0, 1.2, 16);
    let ne = net.element_count();
    let at_knots: Vec<[f64; 3]> = net
        .elements
        .iter()
        .map(|t| t.map(|k| 5e-6 + 10e-6 * radius[k as usize]))
        .collect();
    let v_j: f64 = net
        .areas
        .iter()
        .zip(&at_knots)
        .map(|(a, k)| a / 3.0 * k.iter().sum::<f64>())
        .sum();
    let (q, v_w) = (2e-6, 1e-4);
    let mut s = FlowSolver::with_apertures_at_knots(
        net,
        params(OuterBoundary::NoFlow, v_w),
        &vec![10e-6; ne],
        &at_knots,
        &vec![true; ne],
    )
    .unwrap();
    let (got, balance) = equalised_rise(&mut s, q);
    let want = q * KF / (v_w + v_j);
    println!("storage at the knots: dp/dt = {got:.6e} vs {want:.6e} Pa/s");
    assert!((got / want - 1.0).abs() < 1e-6);
    assert!(balance <= 1e-9);
    // A storage aperture of zero at a conducting element is refused, naming it.
    let mut bad = at_knots.clone();
    bad[3][1] = 0.0;
    let err = s
        .set_apertures_at_knots(&vec![10e-6; ne], &bad, &vec![true; ne])
        .unwrap_err();
    assert!(err.to_string().contains("element 3 "), "{err}");
}

fn borehole_solver(open_hole: [f64; 2]) -> (FlowSolver, usize) {
    let p = small_borehole();
    let mesh = generate(&p).unwrap();
    let model = BlockModel::build(
        &mesh,
        &Well {
            axis: p.axis,
            open_hole,
        },
    )
    .unwrap();
    let net = FlowNetwork::from_model(&model).unwrap();
    let ne = net.element_count();
    let mut fp = params(OuterBoundary::Drained, 0.02);
    fp.boundary = [OuterBoundary::Drained; 6];
    fp.boundary[4] = OuterBoundary::NoFlow;
    (
        FlowSolver::new(net, fp, &vec![10e-6; ne], &vec![true; ne]).unwrap(),
        ne,
    )
}

/// The volume balance `injected = well + joints + drained` at every step, to 1e-9 of the
/// gross injected volume, on the small borehole model's whole network: a varied aperture
/// field, crack_flow with a third of the joints intact, rate, shut-in, flow-back and
/// pressure stages, and an aperture change between stages.
#[test]
fn volume_balance_every_step() {
    let (mut s, ne) = borehole_solver([0.2, 0.4]);
    let ap: Vec<f64> = (0..ne)
        .map(|e| 10e-6 * (1.0 + 0.5 * (e as f64 * 0.7).sin()))
        .collect();
    let broken: Vec<bool> = (0..ne).map(|e| e % 3 != 0).collect();
    s.set_apertures(&ap, &conducting(true, &broken)).unwrap();
    let stepping = TimeStepping {
        dt_initial: 1e-4,
        dt_min: 1e-6,
        dt_max: 1.0,
        dp_target: 2e5,
    };
    let mut worst: f64 = 0.0;
    let mut steps = 0;
    let mut check = |r: &blockfrac_sim::flow::StepReport| {
        worst = worst.max(r.balance.relative_error());
        steps += 1;
    };
    let stages = [
        Stage::Rate {
            rate: 1e-4,
            duration: 2.0,
        },
        Stage::Rate {
            rate: 0.0,
            duration: 2.0,
        },
    ];
    run_schedule(&mut s, &stages, &stepping, &mut check).unwrap();
    let ap2: Vec<f64> = ap.iter().map(|a| a * 1.3).collect();
    s.set_apertures(&ap2, &conducting(false, &broken)).unwrap();
    let stages = [
        Stage::Rate {
            rate: -2e-5,
            duration: 1.0,
        },
        Stage::Pressure {
            pressure: P0 + 2e6,
            duration: 2.0,
        },
        Stage::Rate {
            rate: 5e-5,
            duration: 1.0,
        },
    ];
    run_schedule(&mut s, &stages, &stepping, &mut check).unwrap();
    let b = s.balance();
    println!("volume balance: {steps} steps, max relative error {worst:.2e}; injected {:.4e}, well {:.4e}, joints {:.4e}, drained {:.4e}, removed {:.4e} m3", b.injected, b.well, b.joints, b.drained, b.removed);
    assert!(worst <= 1e-9, "balance error {worst}");
}

/// Time steps over a factor of 100 (2, 0.2, 0.02 s; 1.5e6 to 1.5e4 times the explicit
/// limit `V/(K_f sum k)`) give the same well pressure within 1 % during a constant-rate
/// injection into the small borehole model at t = 10 and 20 s. Inside the first seconds
/// of the transient backward Euler's first-order error shows with the coarsest step:
/// measured at t = 4 s (two steps of 2 s) 6.6 % below the finest; 0.3 % with 0.2 s steps,
/// which is asserted.
#[test]
fn time_step_independence() {
    let t_end = 20.0;
    let mut results: Vec<[f64; 3]> = Vec::new();
    for n in [10usize, 100, 1000] {
        let (mut s, _) = borehole_solver([0.2, 0.4]);
        let dt = t_end / n as f64;
        let mut ratio = 0.0;
        let mut at = [0.0; 3];
        for i in 1..=n {
            ratio = s.step(dt, WellControl::Rate(1e-5)).unwrap().explicit_ratio;
            for (k, frac) in [(0, 5), (1, 2), (2, 1)] {
                if i == n / frac {
                    at[k] = s.well_pressure() - P0;
                }
            }
        }
        println!(
            "dt = {dt:.3} s ({n} steps): p_w - P0 at 4, 10, 20 s = {at:?} Pa, dt / explicit limit = {ratio:.3e}"
        );
        results.push(at);
    }
    for (i, r) in results.iter().enumerate() {
        let first = if i == 0 { 1 } else { 0 };
        for k in first..3 {
            assert!((r[k] / results[2][k] - 1.0).abs() < 0.01, "{results:?}");
        }
    }
}

/// A knot both on the open hole and on a drained side is rejected with a message.
#[test]
fn open_hole_on_drained_side_is_an_error() {
    let p = small_borehole();
    let mesh = generate(&p).unwrap();
    let model = BlockModel::build(
        &mesh,
        &Well {
            axis: p.axis,
            open_hole: [0.0, p.size[2]],
        },
    )
    .unwrap();
    let net = FlowNetwork::from_model(&model).unwrap();
    let fp = FlowParams {
        boundary: [OuterBoundary::Drained; 6],
        ..params(OuterBoundary::Drained, 0.01)
    };
    let ne = net.element_count();
    let e = FlowSolver::new(net, fp, &vec![10e-6; ne], &vec![true; ne])
        .err()
        .expect("error");
    assert!(
        e.to_string().contains("open hole and on a drained side"),
        "{e}"
    );
}

/// Whether each element of a disc network lies beyond radius `r` (by its centroid).
fn outer_elements(net: &FlowNetwork, r: f64) -> Vec<bool> {
    net.elements
        .iter()
        .map(|t| {
            let c = t.iter().fold([0.0; 2], |c, &k| {
                let p = net.knot_positions[k as usize];
                [c[0] + p[0] / 3.0, c[1] + p[1] / 3.0]
            });
            (c[0] * c[0] + c[1] * c[1]).sqrt() > r
        })
        .collect()
}

/// The cavitation bound ([`FlowSolver::set_cavitation`]): a closed network whose outer
/// half opens from 10 to 40 um at once. Without the bound its fluid, stretched into the
/// new volume, goes far below zero absolute pressure; with it no knot falls below 0 (1 Pa
/// slack), the voids are counted so that the balance holds to 1e-9 of the injected
/// volume at every step, and once the injection has refilled them the pressure is the
/// closed network's, `P0 + K_f (M / V - 1)` with `M = V_w + V_old + Q t` the fluid (as
/// volume at `P0`) and `V = V_w + V_new` the pore volume, to 1e-6 of `P0` (after 30 s of
/// injection and 60 s shut in); the stored fluid is `M` to 1e-9 at every step.
#[test]
fn cavitation_holds_the_bound_and_conserves_fluid() {
    let build = || {
        let (net, _) = disc(0.1, 1.0, 1.2, 16);
        let ne = net.element_count();
        let outer = outer_elements(&net, 0.5);
        let v_old: f64 = net.areas.iter().sum::<f64>() * 10e-6;
        let a_new: Vec<f64> = outer
            .iter()
            .map(|&o| if o { 40e-6 } else { 10e-6 })
            .collect();
        let v_new: f64 = net.areas.iter().zip(&a_new).map(|(a, w)| a * w).sum();
        let s = FlowSolver::new(
            net,
            params(OuterBoundary::NoFlow, 1e-4),
            &vec![10e-6; ne],
            &vec![true; ne],
        )
        .unwrap();
        (s, a_new, v_old, v_new, ne)
    };
    let min_pressure = |s: &FlowSolver| s.pressures().into_iter().fold(f64::INFINITY, f64::min);

    let (mut free, a_new, _, _, ne) = build();
    free.set_apertures(&a_new, &vec![true; ne]).unwrap();
    free.step(1.0, WellControl::Rate(0.0)).unwrap();
    let unbounded = min_pressure(&free);
    println!(
        "cavitation: without the bound the lowest pressure is {:.3} MPa",
        unbounded / 1e6
    );
    assert!(unbounded < -1e6);
    println!("free: p_w {:.6} MPa", free.well_pressure() / 1e6);

    let (mut s, a_new, v_old, v_new, ne) = build();
    s.set_cavitation(Some(0.0));
    s.set_apertures(&a_new, &vec![true; ne]).unwrap();
    let (q, v_w) = (4e-6, 1e-4);
    let mut lowest = f64::INFINITY;
    let mut worst: f64 = 0.0;
    // Injection time, s.
    let mut t = 0.0;
    // The fluid before the apertures changed.
    let m0 = v_w + v_old;
    let mut stored: f64 = 0.0;
    // 30 s of injection, then 60 s shut in for the pressure to even out.
    for i in 0..90 {
        let rate = if i < 30 { q } else { 0.0 };
        let r = s.step(1.0, WellControl::Rate(rate)).unwrap();
        if i < 30 {
            t += 1.0;
        }
        stored = stored.max((s.stored_fluid() - m0 - q * t).abs() / (q * t));
        lowest = lowest.min(min_pressure(&s));
        worst = worst.max(r.balance.relative_error());
    }
    let m = v_w + v_old + q * t;
    let want = P0 + KF * (m / (v_w + v_new) - 1.0);
    let got = s.well_pressure();
    let highest = s.pressures().into_iter().fold(f64::NEG_INFINITY, f64::max);
    println!(
        "cavitation: knot pressures {:.4} to {:.4} MPa",
        min_pressure(&s) / 1e6,
        highest / 1e6
    );
    println!(
        "cavitation: lowest pressure {lowest:.3e} Pa, worst balance {worst:.2e}, stored fluid off by {stored:.2e} of the injected, final p_w {:.6} MPa vs {:.6} MPa",
        got / 1e6,
        want / 1e6
    );
    assert!(lowest >= -1.0);
    assert!(worst <= 1e-9);
    assert!(stored <= 1e-9);
    assert!((got - want).abs() <= 1e-6 * P0);
}

/// Filling from the rock ([`FlowSolver::fill_from_rock`]): the outer half of a closed disc
/// starts conducting at 40 um with the fill capped at 10 um. The rock gives exactly the
/// capped volume (`sum A min(a, cap)` over the new elements, to 1e-12), the balance
/// counts it (to 1e-9), and the rest of the new pore volume is filled from the network:
/// with no injection the pressure falls to the cavitation bound and stays there.
#[test]
fn fill_from_rock_gives_the_capped_volume() {
    let (net, _) = disc(0.1, 1.0, 1.2, 16);
    let ne = net.element_count();
    let outer = outer_elements(&net, 0.5);
    let want: f64 = net
        .areas
        .iter()
        .zip(&outer)
        .filter(|(_, o)| **o)
        .map(|(a, _)| a * 10e-6)
        .sum();
    let inner: Vec<bool> = outer.iter().map(|o| !o).collect();
    let mut s = FlowSolver::new(
        net,
        params(OuterBoundary::NoFlow, 1e-4),
        &vec![10e-6; ne],
        &inner,
    )
    .unwrap();
    s.fill_from_rock(Some(10e-6));
    s.set_cavitation(Some(0.0));
    let m0 = s.stored_fluid();
    s.set_apertures(&vec![40e-6; ne], &vec![true; ne]).unwrap();
    let got = s.balance().from_rock;
    println!("fill from the rock: {got:.6e} m3 against {want:.6e} m3");
    assert!((got / want - 1.0).abs() <= 1e-12);
    for _ in 0..10 {
        let r = s.step(1.0, WellControl::Rate(1e-7)).unwrap();
        assert!(r.balance.relative_error() <= 1e-9);
    }
    let stored = s.stored_fluid() - m0 - want;
    println!("fill from the rock: stored {stored:.6e} m3 of the 1e-6 m3 injected");
    assert!((stored / 1e-6 - 1.0).abs() <= 1e-9);
    let lowest = s.pressures().into_iter().fold(f64::INFINITY, f64::min);
    assert!(lowest.abs() <= 1.0);
}

/// [`params`] with Carter's leak-off coefficient `c_l`, m/s^0.5.
fn leaky(boundary: OuterBoundary, well_volume: f64, c_l: f64) -> FlowParams {
    FlowParams {
        leak_off_coefficient: c_l,
        ..params(boundary, well_volume)
    }
}

/// The acceptance test of Carter's leak-off (DESIGN section 2): a fracture of fixed area
/// opened at t0 loses `2 C_L A sqrt(t - t0)`. A disc fracture (r_w = 0.1 m to 1 m,
/// 100 um, closed rim) is pre-opened and full at P0; the well is held at P0 + 10 MPa
/// (the fluid is at that pressure everywhere within a second: the diffusivity
/// `a^2 K_f / (12 mu)` is 1.8e3 m2/s), so Carter's law holds from the faces' opening,
/// flagged at t0 = 5 s, to 500 s over steps that grow by 1.3 from 0.01 s. Against the
/// independent `2 C_L A sqrt(t - t0)` with `A = pi (1^2 - 0.1^2)` m2, the annulus the
/// disc triangulates (its polygons of 32 sides fall short of it by 0.64 %): the leaked
/// volume within 2 % at every step from 1 s after t0 (against the network's own area, to
/// 1e-9: the step integral is exact), and the well's rate, which feeds it, within 2 % of
/// Carter's mean rate over the last step. Nothing leaks before t0; the balance
/// (injected = stored + leaked) closes to 1e-9 at every step.
#[test]
fn a_fracture_of_fixed_area_loses_carters_volume() {
    let (c_l, t0, dp) = (3e-6, 5.0, 10e6);
    let (net, _) = disc(0.1, 1.0, 1.2, 32);
    let area_net: f64 = net.areas.iter().sum();
    let area = std::f64::consts::PI * (1.0 - 0.01);
    let ne = net.element_count();
    let mut s = FlowSolver::new(
        net,
        leaky(OuterBoundary::NoFlow, 1e-3, c_l),
        &vec![100e-6; ne],
        &vec![true; ne],
    )
    .unwrap();
    let (mut dt, mut worst, mut worst_exact, mut balance) = (0.01f64, 0.0f64, 0.0f64, 0.0f64);
    let mut last = None;
    while s.time() < 500.0 {
        if s.time() >= t0 && s.opening_times()[0].is_infinite() {
            s.set_fracture(&vec![true; ne]).unwrap();
            assert!(s.opening_times().iter().all(|&t| t == t0));
        }
        // Land on t0, then on the end.
        let h = if s.time() < t0 {
            dt.min(t0 - s.time())
        } else {
            dt.min(500.0 - s.time())
        };
        let r = s.step(h, WellControl::Pressure(P0 + dp)).unwrap();
        let b = r.balance;
        balance = balance.max(b.relative_error());
        if r.time <= t0 {
            assert_eq!(b.leaked, 0.0, "leak-off before the opening");
        } else if r.time >= t0 + 1.0 {
            let carter = 2.0 * c_l * (r.time - t0).sqrt();
            worst = worst.max((b.leaked / (carter * area) - 1.0).abs());
            worst_exact = worst_exact.max((b.leaked / (carter * area_net) - 1.0).abs());
        }
        last = Some((r, h));
        dt *= 1.3;
    }
    let (r, h) = last.unwrap();
    let t = r.time;
    let carter_rate = 2.0 * c_l * area_net * ((t - t0).sqrt() - (t - h - t0).sqrt()) / h;
    let rate = r.rate / carter_rate - 1.0;
    let ratio = r.balance.leaked / (2.0 * c_l * area * (t - t0).sqrt());
    println!(
        "Carter leak-off: leaked / (2 C_L A sqrt(t - t0)) = {ratio:.6} at t - t0 = {:.0} s; worst {worst:.2e} (A of the annulus), {worst_exact:.2e} (A of the network, {area_net:.5} m2 vs {area:.5} m2); well rate / Carter's {:.6}; balance {balance:.1e}",
        t - t0,
        1.0 + rate
    );
    assert!(worst <= 0.02, "{worst}");
    assert!(worst_exact <= 1e-9, "{worst_exact}");
    assert!(rate.abs() <= 0.02, "{rate}");
    assert!(balance <= 1e-9, "{balance}");
}

/// The volume balance with leak-off on, and its bound at the pore pressure: a closed
/// disc (1 mm3 well, 100 um) whose rings open one by one (each 0.1 m band at 2 s
/// intervals, the opening times as flagged) takes 1e-5 m3 in 10 s at 1e-6 m3/s, then is
/// shut in. With `C_L = 1e-7` m/s^0.5 the faces leak more than the shut-in holds, so the
/// pressure falls to P0, where the rock takes only what reaches it. At every step the
/// balance `injected = well + joints + leaked` closes to 1e-6 of the injected volume and
/// no pressure is below P0 by more than 1 Pa; at the end (2000 s) every knot is at P0
/// (1 Pa) and the fluid injected is all leaked off (1e-6). While every pressure is above
/// P0, each step leaks Carter's volume of its open elements (to 1e-9 of it).
#[test]
fn leak_off_keeps_the_balance_and_stops_at_the_pore_pressure() {
    let (c_l, q, v_w) = (1e-7, 1e-6, 1e-3);
    let (net, radius) = disc(0.1, 1.0, 1.25, 16);
    let ne = net.element_count();
    let areas = net.areas.clone();
    let elements = net.elements.clone();
    // The ring of every element: its outermost knot's 0.1 m band.
    let band: Vec<usize> = elements
        .iter()
        .map(|t| {
            let r = t.iter().map(|&k| radius[k as usize]).fold(0.0, f64::max);
            ((r - 0.1) / 0.1).ceil().max(1.0) as usize
        })
        .collect();
    let mut s = FlowSolver::new(
        net,
        leaky(OuterBoundary::NoFlow, v_w, c_l),
        &vec![100e-6; ne],
        &vec![true; ne],
    )
    .unwrap();
    let (mut worst, mut lowest, mut carter_err) = (0.0f64, f64::INFINITY, 0.0f64);
    let (mut dt, mut steps, mut bound_reached) = (0.01f64, 0, false);
    let mut starts = Vec::new();
    while s.time() < 2000.0 {
        let t = s.time();
        starts.push(t);
        let open: Vec<bool> = band.iter().map(|&b| t >= 2.0 * (b - 1) as f64).collect();
        s.set_fracture(&open).unwrap();
        let h = if t < 10.0 {
            dt.min(10.0 - t)
        } else {
            dt.min(2000.0 - t)
        };
        let leaked0 = s.balance().leaked;
        let above = s.pressures().iter().all(|&p| p > P0 + 1e3);
        let rate = if t < 10.0 { q } else { 0.0 };
        let r = s.step(h, WellControl::Rate(rate)).unwrap();
        steps += 1;
        let low = s.pressures().into_iter().fold(f64::INFINITY, f64::min) - P0;
        lowest = lowest.min(low);
        worst = worst.max(r.balance.error().abs() / r.balance.gross_injected);
        if above && low > 1e3 {
            // Carter's volume of the open elements over the step, independently.
            let want: f64 = (0..ne)
                .filter(|&e| s.opening_times()[e] <= t)
                .map(|e| {
                    let t0 = s.opening_times()[e];
                    2.0 * c_l * areas[e] * ((t + h - t0).sqrt() - (t - t0).sqrt())
                })
                .sum();
            carter_err = carter_err.max(((r.balance.leaked - leaked0) / want - 1.0).abs());
        } else {
            bound_reached = true;
        }
        dt = (dt * 1.25).min(20.0);
    }
    let b = s.balance();
    let highest = s.pressures().into_iter().fold(f64::NEG_INFINITY, f64::max) - P0;
    let opened = s.opening_times();
    println!(
        "leak-off balance: {steps} steps, worst balance {worst:.1e}, lowest p - P0 {lowest:.3e} Pa, final p - P0 in [{:.3e}, {highest:.3e}] Pa, leaked / injected {:.9}, Carter's step volume to {carter_err:.1e}, opening times {:?} s",
        s.pressures().into_iter().fold(f64::INFINITY, f64::min) - P0,
        b.leaked / b.injected,
        {
            let mut t: Vec<f64> = opened.to_vec();
            t.sort_by(f64::total_cmp);
            t.dedup();
            t
        }
    );
    assert!(
        bound_reached,
        "the pressure never reached P0: the bound is not tested"
    );
    assert!(worst <= 1e-6, "{worst}");
    assert!(lowest >= -1.0, "{lowest}");
    assert!(highest.abs() <= 1.0, "{highest}");
    assert!((b.leaked / b.injected - 1.0).abs() <= 1e-6);
    assert!(carter_err <= 1e-9, "{carter_err}");
    // Every element opened at the start of the first step from its band's time on.
    for (e, &t0) in opened.iter().enumerate() {
        let due = 2.0 * (band[e] - 1) as f64;
        let first = starts.iter().copied().find(|&t| t >= due);
        assert_eq!(Some(t0), first, "element {e}, due at {due} s");
    }
}

/// A leak-off coefficient that is negative or not finite is refused, naming it; fracture
/// flags of the wrong length too. A positive coefficient with no element flagged leaks
/// nothing and gives the pressures of no leak-off, bit for bit.
#[test]
fn leak_off_refuses_bad_input_and_is_off_until_a_face_opens() {
    let (net, _) = disc(0.1, 1.0, 1.2, 16);
    let ne = net.element_count();
    for bad in [-1e-6, f64::NAN, f64::INFINITY] {
        let e = FlowSolver::new(
            net.clone(),
            leaky(OuterBoundary::NoFlow, 1e-4, bad),
            &vec![10e-6; ne],
            &vec![true; ne],
        )
        .err()
        .expect("refused");
        let msg = e.to_string();
        assert!(
            msg.contains("leak_off_coefficient") && msg.contains("must be finite and >= 0"),
            "{msg}"
        );
    }
    let run = |c_l: f64| {
        let mut s = FlowSolver::new(
            net.clone(),
            leaky(OuterBoundary::Drained, 1e-4, c_l),
            &vec![10e-6; ne],
            &vec![true; ne],
        )
        .unwrap();
        for _ in 0..5 {
            s.step(0.5, WellControl::Rate(1e-6)).unwrap();
        }
        s
    };
    let (off, on) = (run(0.0), run(3e-6));
    assert_eq!(on.balance().leaked, 0.0);
    let bits = |s: &FlowSolver| {
        s.pressures()
            .iter()
            .map(|p| p.to_bits())
            .collect::<Vec<_>>()
    };
    assert!(bits(&off) == bits(&on));
    let mut on = on;
    let e = on.set_fracture(&[true]).unwrap_err();
    assert!(e.to_string().contains("fracture flags"), "{e}");
}
