//! Mechanics hot paths on the paper's model (79.9k blocks, 959k unknowns):
//!
//! - `operator_apply`: one force (residual) evaluation `y = A u`, the cost of one explicit
//!   dynamic-relaxation step and of one CG iteration's matrix product. Throughput is in
//!   blocks, so criterion reports the time per block too.
//! - `preconditioner_apply`: one application of the two-level preconditioner (block
//!   Jacobi plus the coarse sparse-Cholesky solve), the other half of a CG iteration.
//! - `coarse_solve`: the coarse correction alone (restriction, the two triangular solves
//!   with the coarse Cholesky factor, prolongation), the dominant part of
//!   `preconditioner_apply`.
//! - `coarse_factor`: building and factoring the coarse level (what a change of the
//!   coarse topology costs, when an opened joint splits a vertex).
//! - `coarse_update_50_joints`: the coarse level's update after the 50 joints nearest a
//!   point by the well open (the groups they split off appended as border functions,
//!   without a refactorisation), and `coarse_solve_bordered`: the coarse correction with
//!   that border.
//! - `explicit_step`: one full dynamic-relaxation step (force evaluation plus the
//!   damped central-difference update), via `relax` with a one-step limit (includes its
//!   mass computation and allocations, so an upper bound).
//!
//! Run: `cargo bench -p blockfrac-sim --bench mech`.

use std::hint::black_box;
use std::time::Duration;

use blockfrac_mesh::generate::{generate, BoreholeBox};
use blockfrac_sim::mech::coarse::{ties, Coarse, Update};
use blockfrac_sim::mech::explicit::{relax, ExplicitSettings};
use blockfrac_sim::mech::pcg::Preconditioner;
use blockfrac_sim::mech::{JointStiffness, Mechanics};
use blockfrac_sim::testing::kirsch_input;
use blockfrac_sim::{BlockModel, Well};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn paper() -> (BlockModel, Mechanics) {
    let mesh = generate(&BoreholeBox::paper()).expect("paper mesh");
    let model = BlockModel::build(
        &mesh,
        &Well {
            axis: [0.0, 0.0, 1.0],
            open_hole: [1.0, 2.0],
        },
    )
    .expect("paper model");
    let kn = 100.0 * 20e9 / 0.2;
    let input = kirsch_input(JointStiffness::Uniform { kn, ks: kn / 2.5 }, 1e-6);
    let open = vec![false; model.joints.len()];
    let mech = Mechanics::new(&model, &input, &open).expect("mechanics");
    (model, mech)
}

fn bench_mech(c: &mut Criterion) {
    let (model, mech) = paper();
    let op = mech.operator();
    let blocks = model.blocks.len() as u64;
    let n = op.len();
    // A smooth, non-trivial displacement field.
    let x: Vec<f64> = (0..n).map(|d| 1e-6 * ((d as f64) * 0.37).sin()).collect();
    let mut y = vec![0.0; n];

    let mut group = c.benchmark_group(format!("paper_model_{blocks}_blocks"));
    group.throughput(Throughput::Elements(blocks));
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(5));
    group.bench_function("operator_apply", |bench| {
        bench.iter(|| op.apply(black_box(&x), black_box(&mut y)))
    });

    let active = vec![true; model.joints.len()];
    group.sample_size(10);
    group.bench_function("coarse_factor", |bench| {
        bench.iter(|| Coarse::new(&model, op, black_box(&active)).expect("coarse factorisation"))
    });
    group.sample_size(20);
    let coarse = Coarse::new(&model, op, &active).expect("coarse factorisation");
    let mut z = vec![0.0; n];
    let mut work = Default::default();
    group.bench_function("coarse_solve", |bench| {
        bench.iter(|| coarse.add_correction(black_box(&x), black_box(&mut z), &mut work))
    });
    // 50 joints opened by the well (the nearest to a point 0.3 m from the axis, in the
    // open hole): the update of a coarse level factored with every joint intact.
    let centre = [0.3, 0.0, 1.5];
    let mut near: Vec<(f64, usize)> = model
        .joints
        .iter()
        .enumerate()
        .map(|(j, jt)| {
            let d: f64 = (0..3).map(|a| (jt.centroid[a] - centre[a]).powi(2)).sum();
            (d, j)
        })
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut open = vec![false; model.joints.len()];
    for &(_, j) in &near[..50] {
        open[j] = true;
    }
    let kn = 100.0 * 20e9 / 0.2;
    let input = kirsch_input(JointStiffness::Uniform { kn, ks: kn / 2.5 }, 1e-6);
    let opened = Mechanics::new(&model, &input, &open).expect("mechanics");
    let op2 = opened.operator();
    let base = Coarse::new(&model, op2, &active).expect("coarse factorisation");
    let now: Vec<bool> = open.iter().map(|o| !o).collect();
    let tie = ties(&now, &vec![0; now.len()]);
    group.bench_function("coarse_update_50_joints", |bench| {
        bench.iter(|| match base.updated(&model, op2, black_box(&tie)) {
            Update::Updated(c) => c,
            _ => panic!("the 50 joints split no coarse node"),
        })
    });
    let Update::Updated(bordered) = base.updated(&model, op2, &tie) else {
        panic!("the 50 joints split no coarse node")
    };
    let mut work = Default::default();
    group.bench_function("coarse_solve_bordered", |bench| {
        bench.iter(|| bordered.add_correction(black_box(&x), black_box(&mut z), &mut work))
    });
    let pre = Preconditioner::new(op, coarse).expect("block Jacobi");
    let mut work = Default::default();
    group.bench_function("preconditioner_apply", |bench| {
        bench.iter(|| pre.apply(op, black_box(&x), black_box(&mut z), &mut work))
    });

    let b = mech.load(&model);
    let b: Vec<f64> = b.iter().zip(&x).map(|(bi, xi)| bi + 1e9 * xi).collect();
    let settings = ExplicitSettings {
        max_steps: 1,
        check_every: 1,
        tolerance: 0.0,
        ..ExplicitSettings::default()
    };
    let mut u = vec![0.0; n];
    group.bench_function("explicit_step_upper_bound", |bench| {
        bench.iter(|| {
            u.fill(0.0);
            let _ = relax(op, black_box(&b), black_box(&mut u), 1.0, &settings);
        })
    });
    group.finish();
}

criterion_group!(benches, bench_mech);
criterion_main!(benches);
