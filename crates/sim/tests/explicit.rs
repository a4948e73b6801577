//! The explicit dynamic-relaxation reference solver against the implicit PCG, on a small
//! borehole model (the Kirsch excavation case): both must reach the same equilibrium.

use std::sync::OnceLock;

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_sim::mech::explicit::{relax, scaled_masses, ExplicitError, ExplicitSettings};
use blockfrac_sim::mech::operator::dot;
use blockfrac_sim::mech::{JointStiffness, MechInput, Mechanics};
use blockfrac_sim::testing::kirsch_input;
use blockfrac_sim::testing::with_threads;
use blockfrac_sim::{BlockModel, Well};

/// Joint stiffness of the test, as kn / (E / h) with E = 20 GPa, h = 0.2 m.
const KN_RATIO: f64 = 100.0;

/// A 0.7 x 0.7 x 0.3 m box around a 0.1 m radius hole: a few thousand blocks.
fn model() -> &'static BlockModel {
    static MODEL: OnceLock<BlockModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        let params = BoreholeBox {
            size: [0.7, 0.7, 0.3],
            axis: [0.0, 0.0, 1.0],
            radius: 0.1,
            far_edge: 0.12,
            wall_edge: 0.0175,
            grading_distance: 0.1,
            ..BoreholeBox::paper()
        };
        let mesh = generate(&params).expect("small borehole mesh");
        BlockModel::build(
            &mesh,
            &Well {
                axis: [0.0, 0.0, 1.0],
                open_hole: [0.1, 0.2],
            },
        )
        .expect("small block model")
    })
}

/// The Kirsch case: in-situ stress diag(-40, -30, -50) MPa (tension-positive), pore
/// pressure 20 MPa, traction on all sides (3-2-1 support).
fn input(tolerance: f64) -> MechInput {
    let kn = KN_RATIO * 20e9 / 0.2;
    kirsch_input(JointStiffness::Uniform { kn, ks: kn / 2.5 }, tolerance)
}

fn mechanics(tolerance: f64) -> Mechanics {
    let m = model();
    let open = vec![false; m.joints.len()];
    Mechanics::new(m, &input(tolerance), &open).expect("mechanics set-up")
}

/// Largest nodal displacement magnitude of `u`, m.
fn max_nodal(u: &[f64]) -> f64 {
    u.chunks(3)
        .map(|d| (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
        .fold(0.0, f64::max)
}

/// The acceptance criterion: the largest nodal displacement difference between
/// the explicit and the implicit solutions of the excavation, both to the default
/// tolerance 1e-6, is at most 1 % of the largest displacement.
#[test]
fn explicit_and_implicit_agree_on_the_kirsch_excavation() {
    let tol = 1e-6;
    let model = model();
    let mut m = mechanics(tol);
    let implicit = m.excavate(model, 20e6).expect("implicit excavation");
    let u_implicit = m.u.clone();
    // Same stage loads, start again from rest at zero displacement.
    m.u.fill(0.0);
    let settings = ExplicitSettings {
        tolerance: tol,
        ..ExplicitSettings::default()
    };
    let explicit = m
        .solve_explicit(model, &settings)
        .expect("explicit excavation");
    let diff: Vec<f64> = m.u.iter().zip(&u_implicit).map(|(a, b)| a - b).collect();
    let umax = max_nodal(&u_implicit);
    let dmax = max_nodal(&diff);
    println!(
        "{} blocks, {} unknowns; implicit: {} CG iterations, {:.3} s (+ set-up {:?}); \
         explicit: {} steps, {:.3} s; ratio {:.2e} / {:.2e}; max |u| {:.4e} m, \
         max |du| {:.3e} m ({:.3e} of max |u|)",
        model.blocks.len(),
        m.unknowns(),
        implicit.iterations,
        implicit.seconds,
        m.setup,
        explicit.steps,
        explicit.seconds,
        implicit.ratio,
        explicit.ratio,
        umax,
        dmax,
        dmax / umax
    );
    assert!(umax > 0.0);
    assert!(explicit.ratio <= tol && implicit.ratio <= tol);
    assert!(
        dmax <= 0.01 * umax,
        "max displacement difference {dmax:.3e} m > 1 % of {umax:.3e} m"
    );
}

/// Determinism contract: one thread and two threads give bit-identical displacements
/// (a fixed number of steps, stopped by the step limit).
#[test]
fn explicit_is_deterministic_for_any_thread_count() {
    let model = model();
    let m = mechanics(1e-7);
    let b = m.load(model);
    // In-situ stage loads are balanced; perturb with a deterministic load pattern.
    let b: Vec<f64> = b
        .iter()
        .enumerate()
        .map(|(d, &x)| {
            if m.operator().is_free(d) {
                x + 1e3 * ((d % 7) as f64 - 3.0)
            } else {
                0.0
            }
        })
        .collect();
    let reference = dot(&b, &b).sqrt();
    let settings = ExplicitSettings {
        tolerance: 1e-12,
        max_steps: 300,
        ..ExplicitSettings::default()
    };
    let run = |threads: usize| {
        with_threads(threads, || {
            let mut u = vec![0.0; b.len()];
            match relax(m.operator(), &b, &mut u, reference, &settings) {
                Err(ExplicitError::NotConverged { stats, .. }) => (u, stats.ratio),
                other => panic!("expected the step limit, got {other:?}"),
            }
        })
    };
    let (u1, r1) = run(1);
    let (u2, r2) = run(2);
    assert_eq!(r1.to_bits(), r2.to_bits());
    assert!(u1.iter().zip(&u2).all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// The mass scaling keeps the step stable: the largest eigenvalue of `M^{-1} A`
/// (power iteration) is at most 4, i.e. `omega_max dt <= 2` at `dt = 1`.
#[test]
fn scaled_masses_bound_the_highest_frequency() {
    let m = mechanics(1e-7);
    let op = m.operator();
    let mass = scaled_masses(op, 0.25);
    // Power iteration on the symmetric M^{-1/2} A M^{-1/2}.
    let s: Vec<f64> = mass
        .iter()
        .map(|&x| if x > 0.0 { 1.0 / x.sqrt() } else { 0.0 })
        .collect();
    let mut x: Vec<f64> = (0..op.len())
        .map(|d| if d % 2 == 0 { s[d] } else { -s[d] } * ((d % 5) as f64 + 1.0))
        .collect();
    let mut y = vec![0.0; x.len()];
    let mut lambda = 0.0;
    for _ in 0..200 {
        let nx = dot(&x, &x).sqrt();
        x.iter_mut().for_each(|v| *v /= nx);
        let sx: Vec<f64> = x.iter().zip(&s).map(|(a, b)| a * b).collect();
        op.apply(&sx, &mut y);
        y.iter_mut().zip(&s).for_each(|(v, b)| *v *= b);
        lambda = dot(&x, &y);
        std::mem::swap(&mut x, &mut y);
    }
    println!("largest eigenvalue of M^-1 A: {lambda:.4} (bound 4)");
    assert!(lambda > 0.5 && lambda <= 4.0, "lambda_max = {lambda}");
}
