//! `blockfrac bench`: whole-run timings on the reference model, in release mode: the
//! first solve (in-situ equilibrium and excavation, medians of repeated runs measured side
//! by side in one process) and the fracturing steps after breakdown (`fracturing.rs`).

mod fracturing;

use std::time::Instant;

use blockfrac_sim::mech::explicit::{ExplicitError, ExplicitSettings};
use blockfrac_sim::mech::{JointStiffness, Mechanics};

use super::{build_model, calibrate, load_case, mech_input, CliError, Console};

/// The median of `v` (NaN if empty).
fn median(v: &mut [f64]) -> f64 {
    percentile(v, 0.5)
}

/// The `q` quantile of `v`, q in [0, 1], as the element at rank `round(q (n - 1))` of
/// the sorted values (NaN if empty).
fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n => v[(q * (n - 1) as f64).round() as usize],
    }
}

/// What `blockfrac bench` is asked to time.
pub struct BenchArgs<'a> {
    /// Repetitions of the first solve (0: skip it).
    pub repeat: usize,
    /// Cap on the explicit solver's steps (0: skip it).
    pub explicit_steps: usize,
    /// Steps timed from breakdown (0: skip the fracturing part).
    pub fracturing_steps: usize,
    /// The case of both parts (`None`: the embedded reference case).
    pub case: Option<&'a std::path::Path>,
}

/// Run the parts of the bench that `args` asks for.
pub fn run(args: &BenchArgs, out: &Console) -> Result<(), CliError> {
    if args.repeat > 0 {
        first_solve(args.case, args.repeat, args.explicit_steps, out)?;
    }
    if args.fracturing_steps > 0 {
        fracturing::run(args.case, args.fracturing_steps, out)?;
    }
    if let Some(mib) = peak_memory_mib() {
        println!("peak memory {mib:.0} MiB");
    }
    Ok(())
}

/// Peak resident memory of this process so far, MiB (Linux `VmHWM`), if known.
fn peak_memory_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// In-situ equilibrium plus excavation of the case `case` (`None`: the reference case),
/// `repeat` times; the CG iteration counts for kn = 10, 100, 1000 E/h. A case meshed
/// finer or coarser gives how the cost grows with the model.
/// With `explicit_steps > 0`, also the explicit dynamic-relaxation solver on the same
/// excavation to the same tolerance, capped at that many steps (extrapolated, as a lower
/// bound, when the cap stops it).
fn first_solve(
    case: Option<&std::path::Path>,
    repeat: usize,
    explicit_steps: usize,
    out: &Console,
) -> Result<(), CliError> {
    let case = load_case(case)?;
    let m = build_model(&case)?;
    let model = &m.blocks;
    let input = mech_input(&case, &calibrate::properties(&case, out)?);
    let open = vec![false; model.joints.len()];
    let p_w = case.wellbore.initial_pressure;
    out.say(format!(
        "model: {} blocks, {} unknowns; mesh {:.2} s",
        model.blocks.len(),
        3 * model.node_positions.len(),
        m.mesh_seconds
    ));
    let fail = |e: blockfrac_sim::mech::MechError| CliError::Failed(e.to_string());
    let (mut total, mut setup, mut factor, mut solve, mut per_it) =
        (vec![], vec![], vec![], vec![], vec![]);
    let mut iterations = 0;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let mut mech = Mechanics::new(model, &input, &open).map_err(fail)?;
        let t_setup = t0.elapsed().as_secs_f64();
        let insitu = mech.solve(model).map_err(fail)?;
        let s = mech.excavate(model, p_w).map_err(fail)?;
        total.push(t0.elapsed().as_secs_f64());
        setup.push(t_setup);
        factor.push(mech.setup.factor_seconds);
        solve.push(s.seconds + insitu.seconds);
        per_it.push(s.seconds / s.iterations.max(1) as f64);
        iterations = s.iterations;
    }
    println!(
        "implicit (PCG, two-level preconditioner), median of {}:",
        total.len()
    );
    println!(
        "  in-situ equilibrium + excavation  {:.2} s",
        median(&mut total)
    );
    println!(
        "  set-up (operator, coarse factor, block Jacobi)  {:.2} s",
        median(&mut setup)
    );
    println!(
        "  of which coarse factorisation  {:.2} s",
        median(&mut factor)
    );
    println!(
        "  solves  {:.2} s; excavation CG iterations {iterations}; {:.1} ms per iteration",
        median(&mut solve),
        1e3 * median(&mut per_it)
    );
    println!("CG iterations of the excavation against joint stiffness (kn = ratio E / h, h local, ks = kn / 2.5):");
    for ratio in [10.0, 100.0, 1000.0] {
        let mut inp = input.clone();
        inp.joints = JointStiffness::Scaled {
            kn_ratio: ratio,
            ks_ratio: ratio / 2.5,
            modulus: inp.elastic.youngs_modulus,
        };
        let mut mech = Mechanics::new(model, &inp, &open).map_err(fail)?;
        let s = mech.excavate(model, p_w).map_err(fail)?;
        println!(
            "  kn = {ratio:>6} E/h: {:>4} iterations, {:.2} s",
            s.iterations, s.seconds
        );
    }
    if explicit_steps > 0 {
        let mut mech = Mechanics::new(model, &input, &open).map_err(fail)?;
        mech.excavate(model, p_w).map_err(fail)?;
        mech.u.fill(0.0);
        let settings = ExplicitSettings {
            tolerance: input.tolerance,
            max_steps: explicit_steps,
            check_every: 100,
            ..ExplicitSettings::default()
        };
        let (stats, converged) = match mech.solve_explicit(model, &settings) {
            Ok(s) => (s, true),
            Err(ExplicitError::NotConverged { stats, .. }) => (stats, false),
            Err(e) => return Err(CliError::Failed(e.to_string())),
        };
        let per_step = stats.seconds / stats.steps.max(1) as f64;
        let implicit = median(&mut solve);
        println!(
            "explicit dynamic relaxation (damping 0.8, mass scaling): {} steps, {:.1} s, {:.1} ms per step, ratio {:.2e}",
            stats.steps,
            stats.seconds,
            1e3 * per_step,
            stats.ratio
        );
        if converged {
            println!(
                "  converged: explicit / implicit time {:.0} (implicit solves {implicit:.2} s)",
                stats.seconds / implicit
            );
        } else if let Some((steps, rate)) = stats.extrapolate_steps(input.tolerance) {
            println!(
                "  stopped at the cap; at {rate:.3} decades per 1,000 steps it needs at least \
                 {steps:.0} steps, {:.0} s: explicit / implicit time at least {:.0} (a lower \
                 bound: the rate keeps falling)",
                steps * per_step,
                steps * per_step / implicit
            );
        }
    }
    Ok(())
}
