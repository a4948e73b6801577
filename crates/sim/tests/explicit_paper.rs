//! Measurement, not a check: explicit dynamic relaxation against the implicit PCG on the
//! paper's model (79.9k blocks), the Kirsch excavation to 1e-6. Ignored by default (it
//! takes minutes); run in release:
//!
//! ```text
//! cargo test -p blockfrac-sim --release --test explicit_paper -- --ignored --nocapture
//! ```
//!
//! Environment: `BLOCKFRAC_TOL` = the tolerance of both solves (default 1e-6),
//! `BLOCKFRAC_KN` = kn / (E / h) (default 100), `BLOCKFRAC_DR_MAX_STEPS`
//! = step cap of the explicit run (default 20,000). If the cap stops the run, the steps to
//! 1e-6 are extrapolated log-linearly from the convergence rate over the last half of the
//! run. The rate keeps falling as the run goes on (the slow, joint-mass-laden continuum
//! modes take over), so the extrapolation is a lower bound, and a poor one from a short
//! run: a 2,000-step cap predicts 7,600 steps, a 10,000-step cap 29,000.
//!
//! Measured (kn = 100 E/h, 2 shared cores, `BLOCKFRAC_DR_MAX_STEPS=100000`): implicit 35 CG
//! iterations, 2.84 s plus 1.51 s factorisation; explicit converged to 1e-6 in 56,400 steps,
//! 1,299 s (23 ms per step with the machine busy; 13.6 ms idle): 457 times the implicit
//! solve, 295 times with its set-up. The convergence stalls near 3.4e-6 between steps
//! 30,000 and 45,000 before it resumes, which is why short runs extrapolate badly. At 1e-6
//! both, the largest displacement difference is 1.1 % of the largest displacement; with
//! `BLOCKFRAC_TOL=1e-7` (implicit 42 iterations to 9.5e-8) the explicit run reached 2.0e-7
//! in 150,000 steps (2,847 s) and the difference fell to 0.74 %.

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_sim::mech::explicit::{ExplicitError, ExplicitSettings};
use blockfrac_sim::mech::{JointStiffness, Mechanics};
use blockfrac_sim::testing::kirsch_input;
use blockfrac_sim::{BlockModel, Well};

fn env_or(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

#[test]
#[ignore = "measurement on the paper model (minutes, release)"]
fn explicit_vs_implicit_on_the_paper_model() {
    let knr = env_or("BLOCKFRAC_KN", 100.0);
    let cap = env_or("BLOCKFRAC_DR_MAX_STEPS", 20_000.0) as usize;
    let tol = env_or("BLOCKFRAC_TOL", 1e-6);
    let mesh = generate(&BoreholeBox::paper()).expect("paper mesh");
    let model = BlockModel::build(
        &mesh,
        &Well {
            axis: [0.0, 0.0, 1.0],
            open_hole: [0.0, 3.0],
        },
    )
    .expect("paper model");
    let kn = knr * 20e9 / 0.2;
    let input = kirsch_input(JointStiffness::Uniform { kn, ks: kn / 2.5 }, tol);
    let open = vec![false; model.joints.len()];
    let mut m = Mechanics::new(&model, &input, &open).expect("mechanics");
    let implicit = m.excavate(&model, 20e6).expect("implicit excavation");
    println!(
        "{} blocks, {} unknowns, kn = {knr} E/h; implicit: {} CG iterations, {:.2} s \
         (+ factorisation {:.2} s, block Jacobi {:.2} s), ratio {:.2e}",
        model.blocks.len(),
        m.unknowns(),
        implicit.iterations,
        implicit.seconds,
        m.setup.factor_seconds,
        m.setup.jacobi_seconds,
        implicit.ratio
    );
    let u_implicit = m.u.clone();
    m.u.fill(0.0);
    let settings = ExplicitSettings {
        tolerance: tol,
        max_steps: cap,
        check_every: 100,
        ..ExplicitSettings::default()
    };
    let (stats, converged) = match m.solve_explicit(&model, &settings) {
        Ok(s) => (s, true),
        Err(ExplicitError::NotConverged { stats, .. }) => (stats, false),
        Err(e) => panic!("{e}"),
    };
    let per_step = stats.seconds / stats.steps.max(1) as f64;
    for &(s, r) in stats
        .history
        .iter()
        .step_by((stats.history.len() / 20).max(1))
    {
        println!("  step {s:>8}  ratio {r:.3e}");
    }
    let umax =
        m.u.iter()
            .zip(&u_implicit)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
    let uref = u_implicit.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    println!(
        "explicit: {} steps, {:.1} s ({:.2} ms/step), ratio {:.3e}, converged {converged}; \
         max |u_e - u_i| component {:.3e} m = {:.3e} of max |u_i|",
        stats.steps,
        stats.seconds,
        1e3 * per_step,
        stats.ratio,
        umax,
        umax / uref
    );
    let setup_implicit = m.setup.factor_seconds + m.setup.jacobi_seconds;
    let (steps, seconds, how) = if converged {
        (stats.steps as f64, stats.seconds, "measured")
    } else {
        let (steps, rate) = stats.extrapolate_steps(tol).expect("a convergence rate");
        println!("  rate over the last half: {rate:.4} decades per 1,000 steps");
        (steps, steps * per_step, "EXTRAPOLATED")
    };
    println!(
        "explicit to {tol:.0e} ({how}): {steps:.0} steps, {seconds:.0} s; implicit {:.2} s \
         ({:.2} s with set-up); ratio of times {:.0} ({:.0} with set-up)",
        implicit.seconds,
        implicit.seconds + setup_implicit,
        seconds / implicit.seconds,
        seconds / (implicit.seconds + setup_implicit)
    );
}
